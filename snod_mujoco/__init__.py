"""S-NOD for wheeled robots among human movers, simulated in MuJoCo.

Implements "Spiking Nonlinear Opinion Dynamics (S-NOD) for Agile Decision-Making"
(Cathcart, Belaustegui, Franci, Leonard): the model and its analysis (`dynamics`,
`analysis`), and a MuJoCo navigation stack around it (`scene` ... `sim`).
"""

__version__ = "0.1.0"
