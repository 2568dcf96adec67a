"""Stage `train@<model>`: train one inference model (SNGAN or U-net, clean or noise) with Lightning."""

import sys

from _common import main_section

from spcomapgan.pipeline.train import run_train

if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: python stages/train.py MODEL   (a key of the `train` section of params.yaml)")
    name = sys.argv[1]
    models = main_section("train")
    if name not in models:
        sys.exit(f"params.yaml: train.{name} not found (models: {', '.join(models)})")
    run_train(name, models[name])
