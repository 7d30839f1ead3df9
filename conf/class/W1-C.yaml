# Object class W1-C: weight W1 (167 g), careful (glass full of water).
name: W1-C
weight: 1
careful: true
color: blue     # the paper's colour for this class
