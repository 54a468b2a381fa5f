"""`python -m snod_mujoco` is the `snod` command."""

from snod_mujoco.cli import main

raise SystemExit(main())
