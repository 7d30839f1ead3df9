# One ordered property with three levels: how full the glass is (empty < half < full).
# Classes empty, half, full; task "3 classes" (with one property, "all, P" is that same task).
name: fill3
class_name: "{fill}"
properties:
  - name: fill
    kind: ordered
    column: fill
    levels:
      - {value: 0, label: empty, word: empty, spellings: ["0 %", "0%"]}
      - {value: 1, label: half, word: half full, spellings: ["50 %", "50%", "half-full"]}
      - {value: 2, label: full, word: full, spellings: ["100 %", "100%"]}
