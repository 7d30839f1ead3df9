# Object class W1-NC: weight W1 (167 g), not careful.
name: W1-NC
weight: 1
careful: false
color: red     # the paper's colour for this class
