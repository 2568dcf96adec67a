# The default models plus the open-plan prior `sngan_open` (docs/method.md#open-plan-prior), which
# the default run does not train: no table of the pipeline uses it, and on recorded homes it loses
# to `sngan_path` (docs/robots.md: session settings). `dvc exp run -S train=open_plan train@sngan_open`
# trains it; the session benchmarks then compare it.
defaults:
  - default
  - model@sngan_open: sngan_open
  - _self_
