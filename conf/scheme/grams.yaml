# One continuous property: the object's weight in grams. Its levels (classes, tasks) are the
# weights found in the data; a conditional generator can be asked for any weight in the range.
name: grams
class_name: "{weight_g}"
properties:
  - name: weight_g
    kind: continuous
    column: weight
    title: weight
    unit: g
    range: [50, 2000]
