# The semantic-mapping table (paper Table II) and its figures.
methods: [spcomapgan, spcomapgan_noise, spcomapgan_path, spcomapgan_mrf, spcomapping, spcoa]
# homes (test-split indices) shown in the maps and uncertainty figures, with the first seed
figure_homes: [0, 1, 2]
dataset: ${plans.source}
