# run.py sets KINEGEN_ROOT to the project root; tests point it (or these keys) elsewhere.
root: ${oc.env:KINEGEN_ROOT,.}
outputs: ${paths.root}/${oc.select:data.outputs,outputs}  # each embedded real dataset has its own (data.outputs)
benchmark: ${paths.root}/outputs/benchmark                 # the cross-dataset board (stage=benchmark)
ablation: ${paths.root}/outputs/ablation/${ablation.name}  # settings switched one at a time (stage=ablation), one folder per conf/ablation/ file
generalise: ${paths.root}/outputs/generalise               # held-out conditions (stage=generalise)
