"""`python -m disasm` runs the command line."""

from .cli.app import main

main()
