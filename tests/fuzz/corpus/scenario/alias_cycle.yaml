estimators: {intrinsic: [{name: paper_ls, options: &o {a: [*o]}}]}
