"""core.memory.keep_freed_memory: glibc keeps a freed large block mapped, so reusing it costs no page faults."""

import platform
import subprocess
import sys
import textwrap

import pytest

from spcomapgan.core.memory import keep_freed_memory

GLIBC = platform.libc_ver()[0] == "glibc"

# 10 rounds of allocating and touching six 24 MiB blocks (a discriminator batch of pairs is 24 MiB; a step's
# activations together are more) and freeing them; prints the minor page faults of the rounds after the first
PROBE = textwrap.dedent("""
    import resource, sys
    import numpy as np
    from spcomapgan.core.memory import keep_freed_memory
    if sys.argv[1] == "keep":
        assert keep_freed_memory()
    def round_():
        blocks = [np.ones(6 << 20, np.float32) for _ in range(6)]
        del blocks
    round_()
    before = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
    for _ in range(10):
        round_()
    print(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - before)
""")


def _faults(mode: str) -> int:
    out = subprocess.run([sys.executable, "-c", PROBE, mode], capture_output=True, text=True, check=True)
    return int(out.stdout.strip())


@pytest.mark.skipif(not GLIBC, reason="keep_freed_memory sets glibc's malloc; this C library is not glibc")
def test_a_freed_large_block_is_reused_without_page_faults():
    default, kept = _faults("default"), _faults("keep")
    # glibc's default trims freed heap back to the system and maps it afresh: ~3,000 faults (4 KiB
    # pages) a round here; kept, the pages stay mapped
    assert default > 10 * 500
    assert kept < default / 50


def test_keep_freed_memory_checks_its_values():
    for kwargs in ({"mmap_threshold": -1}, {"trim_threshold": 1 << 31}):
        with pytest.raises(ValueError, match=next(iter(kwargs))):
            keep_freed_memory(**kwargs)


@pytest.mark.skipif(GLIBC, reason="the fallback is for C libraries other than glibc")
def test_keep_freed_memory_is_a_no_op_elsewhere():
    assert keep_freed_memory() is False


def test_unfilled_empty_tensors_switches_the_fill_off_and_restores_it():
    import torch

    from spcomapgan.core.memory import unfilled_empty_tensors

    before = torch.utils.deterministic.fill_uninitialized_memory
    deterministic = torch.are_deterministic_algorithms_enabled()
    try:
        torch.use_deterministic_algorithms(True)
        torch.utils.deterministic.fill_uninitialized_memory = True
        assert torch.empty(8).isnan().all()  # deterministic mode fills new tensors with NaN
        with unfilled_empty_tensors():
            assert torch.utils.deterministic.fill_uninitialized_memory is False
        assert torch.utils.deterministic.fill_uninitialized_memory is True
        with pytest.raises(RuntimeError), unfilled_empty_tensors():
            raise RuntimeError("restored on errors too")
        assert torch.utils.deterministic.fill_uninitialized_memory is True
    finally:
        torch.use_deterministic_algorithms(deterministic)
        torch.utils.deterministic.fill_uninitialized_memory = before
