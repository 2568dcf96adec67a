# Test conditions C_tmp (docs/method.md#test-conditions), generated once per split and cached by DVC.
rates: [0.025, 0.05, 0.10]
# fraction of kept labels replaced by a wrong class in the noisy conditions
noise: 0.10
seed: 0
# splits to build conditions for
splits: [val, test]
