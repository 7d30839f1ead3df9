# Two properties: the fill level (ordered, empty < half < full) and the object's weight in grams
# (continuous: its levels are the weights found in the data; a conditional generator can be asked
# for any weight in the range). Classes e.g. empty-300g; tasks generated from both properties.
name: fill3_grams
class_name: "{fill}-{weight_g}"
properties:
  - name: fill
    kind: ordered
    column: fill
    levels:
      - {value: 0, label: empty, word: empty}
      - {value: 1, label: half, word: half full}
      - {value: 2, label: full, word: full}
  - name: weight_g
    kind: continuous
    column: weight
    title: weight
    unit: g
    range: [50, 2000]
