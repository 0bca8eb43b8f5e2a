"""``python -m hri_formal``: the ``hri`` command."""

from hri_formal.cli import main

main()
