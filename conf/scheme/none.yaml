# No property: one condition (e.g. handovers of one object). One class, named below; no
# classification task, only fidelity.
name: none
class_name: all
properties: []
