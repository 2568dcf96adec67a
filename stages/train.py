"""Stage `train@<model>`: train one inference model (SNGAN or U-net, clean or noise) with Lightning."""

import sys

from _common import main_section, run_stage

from spcomapgan.completion.train_params import TrainModels
from spcomapgan.pipeline.train import run_train


def main(argv: list[str]) -> None:
    if len(argv) != 1:
        raise ValueError("usage: python stages/train.py MODEL   (a key of the `train` section of params.yaml)")
    models = main_section("train", TrainModels)
    if argv[0] not in models:
        raise KeyError(f"params.yaml: train.{argv[0]} not found (models: {', '.join(models)})")
    run_train(argv[0], models[argv[0]])


if __name__ == "__main__":
    run_stage("train" + "".join(f"@{a}" for a in sys.argv[1:2]), lambda: main(sys.argv[1:]), reuse_freed_memory=True)
