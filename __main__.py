"""``python -m shadebench``: the command line (:mod:`shadebench.cli`)."""
from shadebench.cli import main

raise SystemExit(main())
