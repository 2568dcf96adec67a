"""Stage `inference_models`: the inference-model table (paper Table III) and its example figure."""

from _common import main_section, run_stage

from spcomapgan.evaluation.inference_params import InferenceModelsParams
from spcomapgan.pipeline.inference_models import run_inference_models

if __name__ == "__main__":
    run_stage("inference_models", lambda: run_inference_models(main_section("inference_models", InferenceModelsParams)),
              reuse_freed_memory=True)
