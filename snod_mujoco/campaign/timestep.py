"""The physics step of every campaign sample, unless the campaign file's `[base.physics]` sets
one: `sampling.assemble` writes it into each sample, `randomize` checks the timing of every
sample against it. Its own module so that both read it and neither imports the other."""

from __future__ import annotations

# [s]. An exported sample writes it in its `[physics]` table, so `snod run` of the export gives
# its row. It is the coarsest step that flipped no outcome of S-NOD, the best NOD and goal-only
# on any family's 200 samples: 2.5, 4 and 5 ms all flip crowd outcomes (2-22 of 200 per variant,
# more at 2.5 than at 4 ms: the crowd is chaotic, not under-resolved), while the seven
# single-human families flip none at 4 or 5 ms (docs/design.md, "The campaigns' physics step";
# 3 ms does not divide the 0.1 s control period). So campaigns keep 2 ms, as single runs do.
CAMPAIGN_TIMESTEP = 0.002
