"""`python -m gaitdsl.cli`: the same as the `gaitc` command."""

from . import main

main()
