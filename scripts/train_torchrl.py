"""MAPPO / IPPO with TorchRL: ``python scripts/train_torchrl.py train --out runs/mappo`` (the
logic is :mod:`uavsb3.integrations.torchrl_mappo`; ``--help`` lists the options)."""

from uavsb3.integrations.torchrl_mappo import main

if __name__ == "__main__":
    raise SystemExit(main())
