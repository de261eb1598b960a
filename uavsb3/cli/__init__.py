"""The command-line tools a user runs (layer 8, docs/architecture.md): one ``uavsb3`` command
(:mod:`uavsb3.cli.main`, also ``python -m uavsb3``) whose registry maps each subcommand to a
``main(argv=None) -> int`` here or in :mod:`uavsb3.experiments`, imported only when it runs;
``uavsb3 --help`` lists them. Installed by ``pip install`` (setup.cfg
``[options.entry_points]``); ``scripts/<name>.py`` runs the same function from a checkout.

The plain commands live here, one module each:

============================  ================================  ============================
command                       module                            checkout script
============================  ================================  ============================
``uavsb3 train``              :mod:`uavsb3.cli.train`           ``scripts/train.py``
``uavsb3 evaluate``           :mod:`uavsb3.cli.evaluate`        ``scripts/evaluate.py``
``uavsb3 reproduce``          :mod:`uavsb3.cli.reproduce`       ``scripts/reproduce.py``
``uavsb3 ship``               :mod:`uavsb3.cli.ship_policies`   ``scripts/ship_policies.py``
``uavsb3 finetune``           :mod:`uavsb3.cli.finetune`        ``scripts/finetune.py``
``uavsb3 render``             :mod:`uavsb3.cli.render_episode`  ``scripts/render_episode.py``
============================  ================================  ============================

``uavsb3-train``, ``uavsb3-evaluate``, ``uavsb3-reproduce`` and ``uavsb3-ship`` are aliases of
the first four. The tables, curves, benchmarks, the demo and drop-out are in
:mod:`uavsb3.experiments` (``uavsb3 table ...``, ``uavsb3 curve ...``, ``uavsb3 bench ...``,
``uavsb3 demo``, ``uavsb3 dropout``).

Nothing here is imported by ``import uavsb3``.
"""
