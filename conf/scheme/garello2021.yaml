# The study's 2 x 2 (Garello, Lastrico et al. 2021): glass weight W1 (167 g) / W2 (667 g) x
# carefulness NC (empty glass) / C (full of water). The default scheme (kinegen.scheme).
# Classes W1-NC, W2-NC, W1-C, W2-C (the paper's order and colours, Figure 3); tasks generated:
# the paper's six binary tasks in its order, then "4 classes".
name: garello2021
class_name: "{weight}-{careful}"
properties:
  - name: weight
    kind: ordered
    column: weight              # trial-sheet / manifest column
    levels:
      - {value: 1, label: W1, word: light, spellings: ["167"]}
      - {value: 2, label: W2, word: heavy, spellings: ["667"]}
  - name: careful
    kind: ordered
    column: carefulness
    title: carefulness          # how messages name it
    levels:
      - {value: false, label: NC, word: not careful, spellings: ["0", "no"]}
      - {value: true, label: C, word: careful, spellings: ["1", "yes"]}
class_order: [W1-NC, W2-NC, W1-C, W2-C]
colors: {W1-NC: tab:red, W2-NC: tab:green, W1-C: tab:blue, W2-C: gold}
