"""The human movers: scripted walkers today (`scripts`), functions of time."""
