"""The command-line tools a user runs (layer 8, docs/architecture.md): each module is one
command with ``main(argv=None) -> int``, installed as a console script by ``pip install``
(setup.cfg ``[options.entry_points]``) and run from a checkout as ``scripts/<name>.py``.

========================  ==============================  ==============================
command                   module                          checkout script
========================  ==============================  ==============================
``uavsb3-train``          :mod:`uavsb3.cli.train`         ``scripts/train.py``
``uavsb3-evaluate``       :mod:`uavsb3.cli.evaluate`      ``scripts/evaluate.py``
``uavsb3-reproduce``      :mod:`uavsb3.cli.reproduce`     ``scripts/reproduce.py``
``uavsb3-ship``           :mod:`uavsb3.cli.ship_policies` ``scripts/ship_policies.py``
========================  ==============================  ==============================

Nothing here is imported by ``import uavsb3``.
"""
