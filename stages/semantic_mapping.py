"""Stage `semantic_mapping`: the semantic-mapping table (paper Table II) and its figures."""

from _common import main_section, run_stage

from spcomapgan.evaluation.semantic_params import SemanticMappingParams
from spcomapgan.pipeline.semantic_mapping import run_semantic_mapping

if __name__ == "__main__":
    run_stage("semantic_mapping", lambda: run_semantic_mapping(main_section("semantic_mapping", SemanticMappingParams)))
