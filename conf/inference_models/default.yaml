# The inference-model table (paper Table III).
methods: [sngan, sngan_noise, unet, unet_noise, sngan_paper, nn, nn_wall]
batch_size: 64
# test plans shown in the Fig. 8-like figure, and the condition they are shown under
figure_plans: [0, 1, 2, 3]
figure_condition: r10_clean_missing
# data set name, for quoting the paper's figures beside ours
dataset: ${plans.source}
