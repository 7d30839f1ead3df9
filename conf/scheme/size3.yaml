# One ordered property with three levels: the object's size (small < medium < large), as in the
# public reach-to-grasp recordings (labels S / M / L).
name: size3
class_name: "{size}"
properties:
  - name: size
    kind: ordered
    column: size
    levels:
      - {value: 0, label: S, word: small}
      - {value: 1, label: M, word: medium}
      - {value: 2, label: L, word: large}
