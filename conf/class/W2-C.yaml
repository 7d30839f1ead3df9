# Object class W2-C: weight W2 (667 g), careful (glass full of water).
name: W2-C
weight: 2
careful: true
color: yellow     # the paper's colour for this class
