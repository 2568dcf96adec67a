# Shared defaults of every inference model; each model file below overrides what differs.
seed: 0
# the SNGANs: 1 epoch of adversarial fine-tuning from a U-net (warm_start; sngan_paper from
# unet_paper); the U-nets train for 5 (docs/method.md#training-schedules)
max_epochs: 1
# training batches; null = no step limit
max_steps: null
accelerator: auto
devices: auto
# lightning.Trainer(strategy=, num_nodes=): several processes or GPUs, e.g. strategy: ddp with
# devices: 2 (accelerator: cpu runs gloo); only global rank 0 writes outputs (docs/experiments.md)
strategy: auto
num_nodes: 1
# continue a killed run from data/resume/<model>/last.ckpt (written after every epoch; used only
# when the settings, data and code match, removed after success); false: always start fresh
resume: true
num_threads: null
lr: 2.0e-4
lr_d: null
betas: [0.5, 0.999]
lambda_rec: 10.0
lambda_adv: 1.0
base_channels: 24
max_channels: 128
bottleneck_size: 2
norm: batch
dropout: 0.0
spectral_norm: true
# [choice, beyond the paper] feed the generator the wall-aware flood of the seeds (networks.propagate_seeds)
seed_propagation: true
d_base_channels: 16
d_max_channels: 128
d_n_layers: 3
batch_size: 32
# training conditions, drawn fresh every epoch; with rho_min each map's rate is uniform in [rho_min, rho]
rho: 0.10
rho_min: 0.025
noise: 0.0
# probability that a training map has half of its rooms' seeds deleted (0 = the paper's protocol)
p_missing: 0.5
# probability of path-shaped seeds instead of uniform ones
p_path: 0.0
path_steps: null
path_radius: 0
augment: true
# the open-plan prior: probability that a training map loses every interior wall (p_open_all) or
# the walls between rooms of one zone (p_open; open_zones: groups of class names)
p_open: 0.0
p_open_all: 0.0
open_zones: null
# validation conditions (fixed, seeded)
val_rho: null
val_noise: null
val_missing: false
# validation plans (a subset keeps validation cheap)
val_plans: 100
# [choice, beyond the paper] the learning-rate schedule (docs/method.md#training-schedules):
# constant, or cosine (both rates follow a half cosine to 0 over the run's batches)
lr_schedule: cosine
# another model (a key of train) whose trained generator starts this one, and the folder DVC
# watches for it: data/models/<warm_start> (data/params_checked.txt, a dep anyway, without one)
warm_start: null
warm_start_dep: data/params_checked.txt
# lightning.Trainer(precision=): 32-true, bf16-mixed, or auto (bf16-mixed where the CPU or GPU
# has native bf16 units: ~1.5x faster steps there, the same validation plateau; the weights then
# depend on the machine: pin 32-true or bf16-mixed for byte-identical models across machines)
precision: auto
# [choice] torch.compile the networks' training forwards (auto: where a C++ compiler is on the PATH
# and the run has at least compile_min_batches training batches: the first compilation takes ~45 s
# on 2 cores, then each batch is ~20-36 ms faster, so it pays only for long runs; the default
# run's models train 156-780 batches and HOME'S 312-1,248: eager). The weights depend on it: pin
# true or false for byte-identical models across machines
compile: auto
compile_min_batches: 2000
# drop the epoch's last, short batch (8 of 5,000 maps; each epoch draws a fresh order): every
# training batch has one shape, so the compiled step is built once
drop_last: true
# DataLoader worker processes for conditions, augmentation and seed propagation (0: in the
# training process); the batches do not depend on it
num_workers: 0
