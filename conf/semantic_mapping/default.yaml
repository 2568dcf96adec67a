# The semantic-mapping table (paper Table II) and its figures.
# rows of the table with their printed names: the methods the infer stage ran
methods: ${infer.methods}
# homes (test-split indices) shown in the maps and uncertainty figures, with the first seed
figure_homes: [0, 1, 2]
dataset: ${plans.source}
