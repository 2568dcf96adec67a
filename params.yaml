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
  margin_m: 0.3
  snap_radius_m: 0.5
  count_scale: 100
  stop_words: english
  min_region_m2: 0.25
  top_words: 5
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
