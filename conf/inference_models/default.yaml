# The inference-model table (paper Table III).
# rows of the table, in order: a trained model (a key of `train`) or a rule-based baseline (nn,
# nn_wall), each with the name printed in the tables, figures and the report
methods:
  sngan: SNGAN
  sngan_noise: SNGAN (noise)
  unet: U-net
  unet_noise: U-net (noise)
  sngan_paper: SNGAN (paper protocol)
  unet_paper: U-net (paper protocol)
  nn: NN
  nn_wall: NN (wall-aware)
batch_size: 64
# test plans shown in the Fig. 8-like figure, and the condition they are shown under
figure_plans: [0, 1, 2, 3]
figure_condition: r10_clean_missing
# data set name, for quoting the paper's figures beside ours
dataset: ${plans.source}
# headline.json (the DVC metrics of this table; metrics.json keeps every number): at `rate`,
# per condition, the best learned model of the table beside `baseline`
headline: {rate: r10, baseline: nn_wall, stats: [acc, ari]}
