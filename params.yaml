# Composed from conf/ by `spcomapgan compose` (or `dvc exp run`). Edit conf/, not this file.
plans:
  source: procedural
  root: null
  dep: src/spcomapgan/plans/procedural
  seed: 0
  splits: {train: 5000, val: 200, test: 100}
  classes: [living_room, kitchen, bedroom, bathroom, toilet, washroom, closet, balcony, corridor, entrance]
  category_map: {living_room: living_room, kitchen: kitchen, bedroom: bedroom, bathroom: bathroom, toilet: toilet,
    washroom: washroom, closet: closet, balcony: balcony, corridor: corridor, entrance: entrance}
  generator:
    min_rooms: 3
    max_rooms: 12
    outline_weights: {rect: 0.4, L: 0.25, T: 0.15, U: 0.2}
    wall_thickness: 0.12
    door_width: 0.8
rasterise:
  grid_size: 64
  margin_cells: 2
  min_wall_cells: 1
  shard_size: 1000
  strict: false
  n_jobs: -1
  preview: {plans: 16, columns: 8, cell_px: 4}
conditions:
  rates: [0.025, 0.05, 0.1]
  noise: 0.1
  seed: 0
  splits: [val, test]
train:
  sngan:
    seed: 0
    max_epochs: 1
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.0002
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
    seed_propagation: true
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: 0.025
    noise: 0.0
    p_missing: 0.5
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: unet
    warm_start_dep: data/models/unet
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: sngan
  sngan_noise:
    seed: 0
    max_epochs: 1
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.0002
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
    seed_propagation: true
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: 0.025
    noise: 0.1
    p_missing: 0.5
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: unet_noise
    warm_start_dep: data/models/unet_noise
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: sngan
  unet:
    seed: 0
    max_epochs: 5
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.001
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
    seed_propagation: true
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: 0.025
    noise: 0.0
    p_missing: 0.5
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: null
    warm_start_dep: data/params_checked.txt
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: unet
  unet_noise:
    seed: 0
    max_epochs: 5
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.001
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
    seed_propagation: true
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: 0.025
    noise: 0.1
    p_missing: 0.5
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: unet
    warm_start_dep: data/models/unet
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: unet
  unet_paper:
    seed: 0
    max_epochs: 5
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.001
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
    seed_propagation: false
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: null
    noise: 0.0
    p_missing: 0.0
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: null
    warm_start_dep: data/params_checked.txt
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: unet
  sngan_paper:
    seed: 0
    max_epochs: 1
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.0002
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
    seed_propagation: false
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: null
    noise: 0.0
    p_missing: 0.0
    p_path: 0.0
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: unet_paper
    warm_start_dep: data/models/unet_paper
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: sngan
  sngan_path:
    seed: 0
    max_epochs: 1
    max_steps: null
    accelerator: auto
    devices: auto
    strategy: auto
    num_nodes: 1
    resume: true
    num_threads: null
    lr: 0.0002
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
    seed_propagation: true
    d_base_channels: 16
    d_max_channels: 128
    d_n_layers: 3
    batch_size: 32
    rho: 0.1
    rho_min: 0.025
    noise: 0.0
    p_missing: 0.5
    p_path: 0.5
    path_steps: null
    path_radius: 0
    augment: true
    p_open: 0.0
    p_open_all: 0.0
    open_zones: null
    val_rho: null
    val_noise: null
    val_missing: false
    val_plans: 100
    lr_schedule: cosine
    warm_start: unet
    warm_start_dep: data/models/unet
    precision: auto
    compile: auto
    compile_min_batches: 2000
    drop_last: true
    num_workers: 0
    mode: sngan
inference_models:
  methods: {sngan: SNGAN, sngan_noise: SNGAN (noise), unet: U-net, unet_noise: U-net (noise), sngan_paper: SNGAN
      (paper protocol), unet_paper: U-net (paper protocol), nn: NN, nn_wall: NN (wall-aware)}
  batch_size: 64
  figure_plans: [0, 1, 2, 3]
  figure_condition: r10_clean_missing
  dataset: procedural
  headline:
    rate: r10
    baseline: nn_wall
    stats: [acc, ari]
observe:
  features: {name: place_model, n_scene_classes: 205, concentration: 20.0, confusion: 0.1, seed: 0, dep: src/spcomapgan/observe/features.py,
    weights_dep: src/spcomapgan/observe/features.py}
  splits: {val: 10, test: 10}
  seeds: [0, 1, 2]
  n_steps: 200
  tours:
    greedy: {policy: greedy}
    detour: {policy: detour, p_detour: 0.3, p_revisit: 0.3}
  missing_fraction: 0.5
  words: {p_speak: 0.3, word_noise: 0.0}
infer:
  methods: {spcomapgan: SpCoMapGAN (uniform-seed generator), spcomapgan_noise: SpCoMapGAN (noisy uniform-seed
      generator), spcomapgan_path: SpCoMapGAN (generator trained on tour seeds), spcomapgan_mrf: SpCoMapGAN
      + MRF (uniform-seed generator), spcomapgan_fallback: SpCoMapGAN + data-set class names (ablation),
    spcomapgan_words: SpCoMapGAN word-anchored (session settings), spcomapping: SpCoMapping (authors'
      hyperparameters), spcomapping_tuned: SpCoMapping (tuned on validation homes), spcoa: SpCoA (default
      hyperparameters), spcoa_tuned: SpCoA (tuned on validation homes)}
  count_scale: 100
  tfidf: false
  torch_threads: 1
  n_jobs: -1
  spcomapgan: {sampler: spcomapgan, generator: sngan, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100, n_cycles: 10,
    name_fallback: false}
  spcomapgan_noise: {sampler: spcomapgan, generator: sngan_noise, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100,
    n_cycles: 10, name_fallback: false}
  spcomapgan_path: {sampler: spcomapgan, generator: sngan_path, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100,
    n_cycles: 10, name_fallback: false}
  spcomapgan_mrf: {sampler: spcomapgan_mrf, generator: sngan, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100,
    n_cycles: 10, gamma: 2.1, n_mrf_sweeps: 50, mrf_burn_in: 15, name_fallback: false}
  spcomapgan_fallback: {sampler: spcomapgan, generator: sngan, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100,
    n_cycles: 10, name_fallback: true}
  spcomapgan_words: {sampler: spcomapgan, generator: sngan_path, alpha: 1.0, chi: 1.0, beta: 0.1, burn_in: 100,
    n_cycles: 10, name_fallback: false, condition: words, naming: region, word_weight: 1.0, image_weight: 1.0,
    local_rho: 0.5, local_scale: 4.0, alignment: one_to_one, completion: sample, output: mean}
  spcomapping: {sampler: spcomapping, n_concepts: 120, alpha: 100000.0, chi: 1.0, beta: 0.1, gamma: 2.1,
    n_sweeps: 100, init_unobserved: nearest}
  spcomapping_tuned: {tuned: true}
  spcoa: {sampler: spcoa, n_concepts: 10, n_positions: 10, alpha: 1.0, chi: 1.0, beta: 0.1, n_sweeps: 100}
  spcoa_tuned: {tuned: true}
tune:
  infer:
    methods: {spcomapgan: SpCoMapGAN (uniform-seed generator), spcomapgan_noise: SpCoMapGAN (noisy uniform-seed
        generator), spcomapgan_path: SpCoMapGAN (generator trained on tour seeds), spcomapgan_mrf: SpCoMapGAN
        + MRF (uniform-seed generator), spcomapgan_fallback: SpCoMapGAN + data-set class names (ablation),
      spcomapgan_words: SpCoMapGAN word-anchored (session settings), spcomapping: SpCoMapping (authors'
        hyperparameters), spcomapping_tuned: SpCoMapping (tuned on validation homes), spcoa: SpCoA (default
        hyperparameters), spcoa_tuned: SpCoA (tuned on validation homes)}
    count_scale: 100
    tfidf: false
    spcomapping: {sampler: spcomapping, n_concepts: 120, alpha: 100000.0, chi: 1.0, beta: 0.1, gamma: 2.1,
      n_sweeps: 100, init_unobserved: nearest}
    spcoa: {sampler: spcoa, n_concepts: 10, n_positions: 10, alpha: 1.0, chi: 1.0, beta: 0.1, n_sweeps: 100}
  criterion: [word_acc, ari]
  tour: greedy
  n_jobs: -1
  far_radius_m: 1.0
  methods:
    spcomapping_tuned:
      base: spcomapping
      grid:
        n_concepts: [10, 30, 120]
        gamma: [1.5, 2.1, 2.6, 3.0]
    spcoa_tuned:
      base: spcoa
      grid:
        n_concepts: [5, 10, 20]
        n_positions: [5, 10, 20]
  sensitivity: {method: spcomapping_tuned, x: gamma, lines: n_concepts}
semantic_mapping:
  methods: {spcomapgan: SpCoMapGAN (uniform-seed generator), spcomapgan_noise: SpCoMapGAN (noisy uniform-seed
      generator), spcomapgan_path: SpCoMapGAN (generator trained on tour seeds), spcomapgan_mrf: SpCoMapGAN
      + MRF (uniform-seed generator), spcomapgan_fallback: SpCoMapGAN + data-set class names (ablation),
    spcomapgan_words: SpCoMapGAN word-anchored (session settings), spcomapping: SpCoMapping (authors'
      hyperparameters), spcomapping_tuned: SpCoMapping (tuned on validation homes), spcoa: SpCoA (default
      hyperparameters), spcoa_tuned: SpCoA (tuned on validation homes)}
  figure_homes: [0, 1, 2]
  figure_conditions: [all, half]
  far_radius_m: 1.0
  dataset: procedural
  headline:
    conditions: [all, half]
    stats: [word_acc, ari]
    methods: [spcomapgan_path, spcomapgan_words, spcomapping_tuned, spcoa_tuned]
session:
  aliases:
    living_room: [living, living_room, lounge, sofa_room]
    kitchen: [kitchen, dining, dining_room]
    bedroom: [bedroom, bed_room]
    bathroom: [shower, bath, bathroom, shower_room]
    toilet: [toilet, restroom, lavatory, wc]
    washroom: [washroom, washing_room, dressing_room]
    closet: [closet, wardrobe, storage]
    balcony: [balcony, veranda]
    corridor: [corridor, hall, hallway]
    entrance: [entrance, genkan, entryway]
  arrangement:
    source: 'taught homes: 3LDK_01 (128 of 150 positions), 3LDK_02 (125 of 150 positions), 3LDK_03 (132
      of 150 positions), 3LDK_04 (143 of 150 positions)'
    homes: [3LDK_01, 3LDK_02, 3LDK_03, 3LDK_04]
    bin_m: 0.5
    smoothing: 12.0
    names: ["\u30AD\u30C3\u30C1\u30F3", "\u30C0\u30A4\u30CB\u30F3\u30B0", "\u30C8\u30A4\u30EC", "\u30EA\u30D3\
        \u30F3\u30B0", "\u5BDD\u5BA4", "\u6D17\u9762\u6240", "\u7384\u95A2", "\u98A8\u5442"]
    counts:
      "\u30AD\u30C3\u30C1\u30F3": {"\u30AD\u30C3\u30C1\u30F3": 272 336 152 62 14 4 0 0 0 0 0 0 0 0 0 0
          0 0 0 0 0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 1 69 187 199 155 95 74 70 36 14 0 0 0 0 0
          0 0 0 0 0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 0 0 3 5 14 85 135 89 118 227 130 24 28 31 6 2 3 0
          0 0 0 0 0, "\u30EA\u30D3\u30F3\u30B0": 0 0 7 35 42 80 81 61 67 75 48 57 77 119 86 27 8 0 0 0
          0 0 0 0, "\u5BDD\u5BA4": 0 0 2 33 59 39 32 42 98 135 178 208 236 262 218 200 174 122 64 62 72
          56 34 29, "\u6D17\u9762\u6240": 0 0 0 0 3 92 192 150 73 58 35 40 73 52 49 33 11 6 3 0 0 0 0
          0, "\u7384\u95A2": 0 0 0 0 0 0 0 0 4 56 138 162 78 31 9 14 15 12 4 2 0 0 0 0, "\u98A8\u5442": 0
          0 0 0 2 16 73 105 82 64 89 50 20 30 30 28 9 2 0 0 0 0 0 0}
      "\u30C0\u30A4\u30CB\u30F3\u30B0": {"\u30AD\u30C3\u30C1\u30F3": 1 69 187 199 155 95 74 70 36 14 0
          0 0 0 0 0 0 0 0 0 0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 250 258 152 108 70 2 0 0 0 0 0
          0 0 0 0 0 0 0 0 0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 0 29 59 72 98 112 176 129 18 41 39 24 37
          43 17 3 3 0 0 0 0 0 0, "\u30EA\u30D3\u30F3\u30B0": 0 0 0 11 44 80 115 170 154 108 67 68 40 13
          0 0 0 0 0 0 0 0 0 0, "\u5BDD\u5BA4": 0 0 0 0 0 22 79 166 164 191 290 286 242 241 174 134 148
          76 63 49 29 1 0 0, "\u6D17\u9762\u6240": 0 3 39 75 86 74 91 120 124 137 79 27 8 4 3 0 0 0 0
          0 0 0 0 0, "\u7384\u95A2": 0 0 0 1 16 28 40 149 100 54 38 33 25 24 16 1 0 0 0 0 0 0 0 0, "\u98A8\u5442": 0
          0 0 0 0 3 38 118 125 107 102 75 29 3 0 0 0 0 0 0 0 0 0 0}
      "\u30C8\u30A4\u30EC": {"\u30AD\u30C3\u30C1\u30F3": 0 0 0 3 5 14 85 135 89 118 227 130 24 28 31 6
          2 3 0 0 0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 0 29 59 72 98 112 176 129 18 41 39 24 37
          43 17 3 3 0 0 0 0 0 0, "\u30C8\u30A4\u30EC": 580 206 6 20 0 6 18 2 0 2 0 0 0 0 0 0 0 0 0 0 0
          0 0 0, "\u30EA\u30D3\u30F3\u30B0": 0 0 5 14 9 2 1 12 23 21 78 141 138 124 67 90 60 42 32 8 3
          0 0 0, "\u5BDD\u5BA4": 2 5 5 63 124 73 104 110 228 373 232 156 147 134 119 104 89 91 104 63
          26 3 0 0, "\u6D17\u9762\u6240": 0 5 79 156 309 241 54 10 3 9 4 0 0 0 0 0 0 0 0 0 0 0 0 0, "\u7384\u95A2": 0
          32 121 69 73 77 57 33 3 0 0 0 3 7 18 25 7 0 0 0 0 0 0 0, "\u98A8\u5442": 0 46 112 104 51 55
          133 76 8 0 0 0 0 6 7 2 0 0 0 0 0 0 0 0}
      "\u30EA\u30D3\u30F3\u30B0": {"\u30AD\u30C3\u30C1\u30F3": 0 0 7 35 42 80 81 61 67 75 48 57 77 119
          86 27 8 0 0 0 0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 0 0 11 44 80 115 170 154 108 67 68
          40 13 0 0 0 0 0 0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 0 5 14 9 2 1 12 23 21 78 141 138 124 67 90
          60 42 32 8 3 0 0 0, "\u30EA\u30D3\u30F3\u30B0": 88 186 178 158 86 36 2 0 0 4 2 8 8 12 16 2 0
          0 0 0 0 0 0 0, "\u5BDD\u5BA4": 5 14 22 55 97 111 166 149 126 136 114 104 205 228 214 134 104
          78 51 63 47 43 14 3, "\u6D17\u9762\u6240": 0 0 0 6 18 1 1 0 0 24 87 103 130 137 122 111 81 18
          1 0 0 0 0 0, "\u7384\u95A2": 0 0 1 8 9 12 11 18 31 37 68 63 39 55 51 20 15 15 22 21 12 6 3 0,
        "\u98A8\u5442": 0 0 0 2 4 3 7 9 2 0 0 3 27 55 127 123 118 61 24 5 0 0 0 0}
      "\u5BDD\u5BA4": {"\u30AD\u30C3\u30C1\u30F3": 0 0 2 33 59 39 32 42 98 135 178 208 236 262 218 200
          174 122 64 62 72 56 34 29, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 0 0 0 0 22 79 166 164 191 290
          286 242 241 174 134 148 76 63 49 29 1 0 0, "\u30C8\u30A4\u30EC": 2 5 5 63 124 73 104 110 228
          373 232 156 147 134 119 104 89 91 104 63 26 3 0 0, "\u30EA\u30D3\u30F3\u30B0": 5 14 22 55 97
          111 166 149 126 136 114 104 205 228 214 134 104 78 51 63 47 43 14 3, "\u5BDD\u5BA4": 374 670
          444 370 276 348 298 388 384 332 316 352 336 328 196 166 162 156 116 56 8 4 4 0, "\u6D17\u9762\u6240": 1
          1 0 16 42 35 73 128 136 181 222 325 325 228 133 97 153 131 39 5 0 0 0 0, "\u7384\u95A2": 0 0
          0 0 0 26 52 72 80 91 73 77 51 60 119 180 238 201 84 31 7 1 0 0, "\u98A8\u5442": 0 0 0 0 0 0
          23 72 59 43 100 128 107 116 159 200 177 125 90 75 42 17 1 0}
      "\u6D17\u9762\u6240": {"\u30AD\u30C3\u30C1\u30F3": 0 0 0 0 3 92 192 150 73 58 35 40 73 52 49 33
          11 6 3 0 0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 3 39 75 86 74 91 120 124 137 79 27 8 4
          3 0 0 0 0 0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 5 79 156 309 241 54 10 3 9 4 0 0 0 0 0 0 0 0 0
          0 0 0 0, "\u30EA\u30D3\u30F3\u30B0": 0 0 0 6 18 1 1 0 0 24 87 103 130 137 122 111 81 18 1 0
          0 0 0 0, "\u5BDD\u5BA4": 1 1 0 16 42 35 73 128 136 181 222 325 325 228 133 97 153 131 39 5 0
          0 0 0, "\u6D17\u9762\u6240": 370 338 52 2 0 0 0 0 2 14 8 0 0 0 0 0 0 0 0 0 0 0 0 0, "\u7384\u95A2": 0
          0 4 30 77 160 124 35 16 19 20 10 1 3 6 0 0 0 0 0 0 0 0 0, "\u98A8\u5442": 3 13 80 174 174 95
          25 0 4 7 4 0 4 3 0 0 0 0 0 0 0 0 0 0}
      "\u7384\u95A2": {"\u30AD\u30C3\u30C1\u30F3": 0 0 0 0 0 0 0 0 4 56 138 162 78 31 9 14 15 12 4 2 0
          0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 0 0 1 16 28 40 149 100 54 38 33 25 24 16 1 0 0 0
          0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 32 121 69 73 77 57 33 3 0 0 0 3 7 18 25 7 0 0 0 0 0 0 0,
        "\u30EA\u30D3\u30F3\u30B0": 0 0 1 8 9 12 11 18 31 37 68 63 39 55 51 20 15 15 22 21 12 6 3 0, "\u5BDD\u5BA4": 0
          0 0 0 0 26 52 72 80 91 73 77 51 60 119 180 238 201 84 31 7 1 0 0, "\u6D17\u9762\u6240": 0 0
          4 30 77 160 124 35 16 19 20 10 1 3 6 0 0 0 0 0 0 0 0 0, "\u7384\u95A2": 144 140 50 8 0 0 0 0
          0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 0, "\u98A8\u5442": 1 2 17 58 106 55 15 0 0 0 0 0 7 9 17 18 5 0
          0 0 0 0 0 0}
      "\u98A8\u5442": {"\u30AD\u30C3\u30C1\u30F3": 0 0 0 0 2 16 73 105 82 64 89 50 20 30 30 28 9 2 0 0
          0 0 0 0, "\u30C0\u30A4\u30CB\u30F3\u30B0": 0 0 0 0 0 3 38 118 125 107 102 75 29 3 0 0 0 0 0
          0 0 0 0 0, "\u30C8\u30A4\u30EC": 0 46 112 104 51 55 133 76 8 0 0 0 0 6 7 2 0 0 0 0 0 0 0 0,
        "\u30EA\u30D3\u30F3\u30B0": 0 0 0 2 4 3 7 9 2 0 0 3 27 55 127 123 118 61 24 5 0 0 0 0, "\u5BDD\u5BA4": 0
          0 0 0 0 0 23 72 59 43 100 128 107 116 159 200 177 125 90 75 42 17 1 0, "\u6D17\u9762\u6240": 3
          13 80 174 174 95 25 0 4 7 4 0 4 3 0 0 0 0 0 0 0 0 0 0, "\u7384\u95A2": 1 2 17 58 106 55 15 0
          0 0 0 0 7 9 17 18 5 0 0 0 0 0 0 0, "\u98A8\u5442": 182 172 16 0 0 0 0 0 0 0 0 0 0 14 14 0 0
          0 0 0 0 0 0 0}
  margin_m: 0.3
  snap_radius_m: 0.5
  count_scale: 100
  stop_words: english
  min_region_m2: 0.25
  top_words: 5
  name_gate_m: 0.6
  dictionary: false
  place_as_read: false
  eval_place_names: [kitchen, living, bedroom, entrance, toilet, washroom, shower]
  method_overrides:
    spcoa: {n_concepts: 10, n_positions: 10, word_weight: 10.0}
    spcomapgan: {alignment: one_to_one, completion: sample, condition: words, image_weight: 1.0, local_rho: 0.5,
      local_scale: 4.0, naming: region, output: mean, word_weight: 1.0}
    spcomapgan_mrf: {condition: words, gamma: 3.0, local_rho: 0.9, naming: region, word_weight: 10.0}
    spcomapping: {gamma: 3.0, n_concepts: 120, word_weight: 1.0}
  profile: auto
  teaching_share: 0.9
  taught_homes:
    session: {dictionary: true, place_as_read: true, snap_radius_m: 2.0, name_gate_m: 2.0, grid_scale: 1.5,
      clear_obstacles_m2: 1.0}
    method_overrides:
      spcomapgan:
        naming: cell
        name_rho: 0.99
        name_scale: 6.0
        name_prior: 0.25
        name_metric: euclidean
        name_pooling: max
        name_share: 0.5
        name_exclusion: 0.1
        name_shared_classes: [bedroom]
        name_arrangement_weight: 0.5
        name_gate_same: 0.2
  generator: sngan_path
  validation:
    homes: 10
    trials: [0, 1, 2]
    n_steps: 65
    tour: {policy: detour, p_detour: 0.3, p_revisit: 0.3}
    p_open: 0.3
    p_open_all: 0.3
    open_zones: null
    far_m: 0.5
    features:
      name: bank
      root: ../shared/data/spcomapping_sigverse
      max_distance: 0.5
      class_to_place: {living_room: living, kitchen: kitchen, bedroom: bedroom, bathroom: shower, toilet: toilet,
        washroom: washroom, entrance: entrance, corridor: corridor, closet: closet, balcony: null}
    view: cell
    conventions: {}
    words:
      p_speak: 0.3
      p_primary: 1.0
      templates:
        place: ['{place}']
        object: ['{object}']
        wall: [wall]
      template_weights: {place: 0.7, object: 0.25, wall: 0.05}
      vocab:
        living_room:
          names: [living]
          objects: [tv, sofa, table]
          local: []
        kitchen:
          names: [kitchen]
          objects: [refrigerator, chair, table]
          local: []
        bedroom:
          names: [bedroom]
          objects: [bed, shelf]
          local: []
        bathroom:
          names: [shower]
          objects: [bathtub]
          local: []
        toilet:
          names: [toilet]
          objects: [paper]
          local: []
        washroom:
          names: [washroom]
          objects: [mirror, towel]
          local: []
        closet:
          names: [closet]
          objects: [shelf, clothes]
          local: []
        balcony:
          names: [balcony]
          objects: [tree]
          local: []
        corridor:
          names: [corridor]
          objects: [shelf]
          local: []
        entrance:
          names: [entrance]
          objects: [shoes]
          local: []
    passes: 2
    search:
      spcomapgan:
        base: {condition: concepts, naming: region}
        grid:
          condition: [concepts, words]
          word_weight: [1.0, 10.0, 50.0]
          image_weight: [0.0, 1.0]
          local_rho: [0.0, 0.5, 0.9]
          local_scale: [2.0, 4.0, 8.0]
          naming: [concept, region]
          alignment: [one_to_one, best]
          posterior:
          - {completion: sample, output: mean}
          - {completion: argmax, output: final}
      spcomapgan_mrf:
        base: {naming: region}
        grid:
          condition: [concepts, words]
          word_weight: [1.0, 10.0, 50.0]
          local_rho: [0.0, 0.5, 0.9]
          gamma: [1.0, 2.1, 3.0]
          naming: [concept, region]
      spcomapping:
        base: {}
        grid:
          word_weight: [1.0, 10.0, 50.0]
          gamma: [1.5, 2.1, 2.6, 3.0]
          n_concepts: [10, 30, 120]
      spcoa:
        base: {}
        grid:
          word_weight: [1.0, 10.0, 50.0]
          n_concepts: [5, 10, 20]
          n_positions: [5, 10, 20]
report:
  title: SpCoMapGAN reproduction report
  bar_rate: 0.1
  train_models: [sngan, sngan_noise, unet, unet_noise, unet_paper, sngan_paper, sngan_path]
  labels:
    inference_models: {sngan: SNGAN, sngan_noise: SNGAN (noise), unet: U-net, unet_noise: U-net (noise),
      sngan_paper: SNGAN (paper protocol), unet_paper: U-net (paper protocol), nn: NN, nn_wall: NN (wall-aware)}
    semantic_mapping: {spcomapgan: SpCoMapGAN (uniform-seed generator), spcomapgan_noise: SpCoMapGAN (noisy
        uniform-seed generator), spcomapgan_path: SpCoMapGAN (generator trained on tour seeds), spcomapgan_mrf: SpCoMapGAN
        + MRF (uniform-seed generator), spcomapgan_fallback: SpCoMapGAN + data-set class names (ablation),
      spcomapgan_words: SpCoMapGAN word-anchored (session settings), spcomapping: SpCoMapping (authors'
        hyperparameters), spcomapping_tuned: SpCoMapping (tuned on validation homes), spcoa: SpCoA (default
        hyperparameters), spcoa_tuned: SpCoA (tuned on validation homes)}
    train: {sngan_path: SNGAN (path-trained), sngan_open: 'SNGAN (path-trained, open-plan prior)'}
  comparison:
    ours: [spcomapgan, spcomapgan_path]
    baselines:
      SpCoMapping: {reference: spcomapping, tuned: spcomapping_tuned}
      SpCoA: {reference: spcoa, tuned: spcoa_tuned}
    stats: [word_acc, ari, word_acc_far, ari_far]
    target: {condition: half, baseline: SpCoMapping, word_acc: 1.5, ari: 3.0}
  sections:
  - title: HOME'S data set (by hand)
    folder: homes_r2v
    text: The pipeline on the 1,151 public HOME'S plans (`dvc exp run -S experiment=homes_r2v`), its reports
      copied here by hand.
    embed:
    - {file: preview.png, caption: 'First HOME''S test plans, coloured by class'}
    - inference_models/table.md
    - {file: inference_models/examples.png, caption: Example completions on HOME'S plans}
    - semantic_mapping/table.md
    - {file: semantic_mapping/maps.png, caption: Semantic maps of the first HOME'S test homes}
    - {file: semantic_mapping/uncertainty.png, caption: Uncertainty on the HOME'S test homes}
    - tune/table.md
    - {file: tune/sensitivity.png, caption: 'SpCoMapping on the HOME''S validation homes: word accuracy
        and ARI against gamma, one line per L'}
  - title: 'Real robot sessions: SIGVerse (by hand)'
    folder: sigverse
    text: Leave-one-trial-out place-name accuracy on the recorded SIGVerse sessions (`python benchmarks/realspace_trials.py`),
      and `spcomapgan map-session` on room1dk5 with all three trials; copied here by hand (the sessions
      are not part of the default pipeline).
    embed:
    - realspace.md
    - {file: room1dk5/semantic_map.png, caption: 'room1dk5: SpCoMapGAN semantic map (procedural generator)'}
    - {file: room1dk5/uncertainty.png, caption: 'room1dk5: posterior entropy'}
    - room1dk5/regions.md
seed: 0
