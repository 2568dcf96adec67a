# Mapping a recorded robot session (`spcomapgan map-session`) and the real-space evaluation
# (`benchmarks/realspace_trials.py`). The method hyperparameters are those of `infer.<method>`
# (chosen on the procedural homes), the generator is the checkpoint given on the command line.
defaults:
  - aliases: sigverse
  # the arrangement prior of cell naming (docs/method.md#arrangement-prior): how far apart the rooms
  # of a home lie, by name, fitted on the shared SIGVerse 3LDK homes (`spcomapgan fit-arrangement`);
  # its names are Japanese, so it weighs only on sessions whose place names are (the taught profile
  # uses it, name_arrangement_weight below); `none` for none
  - arrangement: ja_3ldk
# free space of the home plus this margin (metres) is cropped before resampling
margin_m: 0.3
# an observation on a cell that is not free after resampling moves to the nearest free cell
# within this radius (metres); farther ones are dropped with a warning and a count
snap_radius_m: 0.5
# image features: probability vectors -> multinomial counts (x count_scale, floored)
count_scale: 100
# stop words removed from utterances before the bag of words ('english', a list, or null)
stop_words: english
# regions (connected same-class components) smaller than this (m^2) are left out of regions.md/csv
min_region_m2: 0.25
# words listed per region in regions.md/csv
top_words: 5
# a position asked within this distance (metres, straight line) of a place name said in the session
# is answered with that name (the name of its nearest hearing; query --positions, place_names_at),
# whatever the map's cell says: what someone said right there is the most direct evidence there is.
# Every method; the map's cells and figures are the method's own (with cell naming, the taught
# profile's gate, its cells too: docs/method.md#cell-naming). Chosen with benchmarks/session_gate_sweep.py
# on the procedural validation tours and the shared SIGVerse recordings (docs/robots.md).
name_gate_m: 0.6
# the room-type dictionary: every word of the aliases file is a word the map can name a room with,
# heard or not (docs/method.md#room-type-dictionary); off: a map names rooms only with words it heard
dictionary: false
# an observation whose grid cell is not free is placed on the cell a question at the same position
# reads (the cell behind its pixel, or the nearest labelled pixel's within snap_radius_m) instead of
# the nearest free grid cell (SemanticMap.cells_at)
place_as_read: false
# the place names scored by the leave-one-trial-out evaluation
eval_place_names: [kitchen, living, bedroom, entrance, toilet, washroom, shower]
# Per method, settings merged over infer.<method> when mapping a session (map-session and the
# real-space benchmark). Chosen by benchmarks/session_validation.py on procedural validation
# homes with session-like observations (the `validation` block below), never on the recorded
# homes it is scored on: reports/sigverse/validation.md; tests/test_session_validation.py checks
# that these equal reports/sigverse/validation_best.json.
method_overrides:
  spcoa: {n_concepts: 10, n_positions: 10, word_weight: 10.0}
  spcomapgan: {alignment: one_to_one, completion: sample, condition: words, image_weight: 1.0, local_rho: 0.5, local_scale: 4.0, naming: region, output: mean, word_weight: 1.0}
  spcomapgan_mrf: {condition: words, gamma: 3.0, local_rho: 0.9, naming: region, word_weight: 10.0}
  spcomapping: {gamma: 3.0, n_concepts: 120, word_weight: 1.0}
# Taught homes (a person named the room at many positions: the SpCoTMHP layout; map-session on such a
# folder, benchmarks/taught_homes.py): settings merged over the ones above and over method_overrides,
# chosen on the shared taught homes 3LDK_01-04 (benchmarks/taught_naming_sweep.py,
# docs/method.md#taught-homes): cell naming (a name per cell from the map's tempered prior, the
# home's class shares, names taught elsewhere excluded but the bedrooms' and the nearest teaching
# of each name; within name_gate_m metres of a teaching, the nearest teaching's name, at the cells
# and at the positions asked, less for a name whose rooms the arrangement prior finds small:
# name_gate_same), the arrangement prior (session.arrangement) at half weight, the
# room-type dictionary, observations placed where questions read,
# and the generator's grid without the map's occupied blobs under 1 m² (furniture, specks and the
# short pieces these maps break their interior walls into).
# Which settings map a session (docs/robots.md#which-settings-map-a-session): `session` (the
# settings above, chosen on procedural tours), `taught` (taught_homes below over them, chosen on
# taught homes) or `auto`: taught for a taught-home folder and for a teaching, a session in which
# at least `teaching_share` of the utterances are one place name each; session for the rest.
profile: auto
teaching_share: 0.9
taught_homes:
  session: {dictionary: true, place_as_read: true, snap_radius_m: 2.0, name_gate_m: 2.0, grid_scale: 1.5,
            clear_obstacles_m2: 1.0}
  method_overrides:
    spcomapgan: {naming: cell, name_rho: 0.99, name_scale: 6.0, name_prior: 0.25, name_metric: euclidean,
                 name_pooling: max, name_share: 0.5, name_exclusion: 0.1, name_shared_classes: [bedroom],
                 name_arrangement_weight: 0.5, name_gate_same: 0.2}
# the trained model whose checkpoint map-session uses (data/models/<generator>/generator.pt), chosen
# on the same validation homes (its SpCoMapGAN scores best); also the generator of the
# `spcomapgan_words` row of the semantic-mapping table
generator: sngan_path
# How benchmarks/session_validation.py makes session-like observations and what it searches.
validation:
  # the first `homes` plans of the validation split, toured once per trial seed
  homes: 10
  trials: [0, 1, 2]
  # about the images of one recorded trial (65 per trial in the SIGVerse sessions)
  n_steps: 65
  tour:
    policy: detour
    p_detour: 0.3
    p_revisit: 0.3
  # recorded homes are often open-plan (1LDK: living, dining and kitchen in one space; simulator
  # homes with only outer walls): a third of the validation homes lose the walls inside a zone,
  # a third every interior wall (completion.open_plan, default zones), one draw per home
  p_open: 0.3
  p_open_all: 0.3
  open_zones: null
  # held-out utterances at least this far (metres) from every training utterance are "far"
  far_m: 0.5
  # the real Places205 outputs recorded in the SIGVerse homes (observe/features=bank)
  features:
    name: bank
    root: ../shared/data/spcomapping_sigverse
    max_distance: 0.5
    class_to_place: {living_room: living, kitchen: kitchen, bedroom: bedroom, bathroom: shower, toilet: toilet,
                     washroom: washroom, entrance: entrance, corridor: corridor, closet: closet, balcony: null}
  # the images show the robot's own cell (cell), or what the camera looks at along the way: a
  # random point (along) or the far end (far) of the ray to the first wall (benchmarks/LOG.md:
  # along and far give the tours the recordings' shape, but the recordings do not support them)
  view: cell
  # per class, the names people use for it: each tour's person says one of them, drawn per tour
  # (e.g. {bathroom: [shower, washroom]}); {}: everyone says the vocabulary's names
  conventions: {}
  # utterances as sparse as the recordings: one word each, a place name (70 %), an object (25 %)
  # or "wall" (5 %), said at 30 % of the steps
  words:
    p_speak: 0.3
    p_primary: 1.0
    templates: {place: ["{place}"], object: ["{object}"], wall: ["wall"]}
    template_weights: {place: 0.7, object: 0.25, wall: 0.05}
    vocab:
      living_room: {names: [living], objects: [tv, sofa, table], local: []}
      kitchen: {names: [kitchen], objects: [refrigerator, chair, table], local: []}
      bedroom: {names: [bedroom], objects: [bed, shelf], local: []}
      bathroom: {names: [shower], objects: [bathtub], local: []}
      toilet: {names: [toilet], objects: [paper], local: []}
      washroom: {names: [washroom], objects: [mirror, towel], local: []}
      closet: {names: [closet], objects: [shelf, clothes], local: []}
      balcony: {names: [balcony], objects: [tree], local: []}
      corridor: {names: [corridor], objects: [shelf], local: []}
      entrance: {names: [entrance], objects: [shoes], local: []}
  # per method: the starting point (merged over infer.<method>) and the values tried, one
  # parameter at a time in this order, `passes` times (sessions.validation.coordinate_search)
  passes: 2
  search:
    # the base names a class from the words heard in its own region (naming: region, which
    # regions.md then reports); the search keeps it unless the other naming scores higher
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
        # the sampled posterior goes with the mean output (its last draw alone is noise); listed
        # first, so it wins a tie: its entropy and query probabilities are posterior ones
        posterior: [{completion: sample, output: mean}, {completion: argmax, output: final}]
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
