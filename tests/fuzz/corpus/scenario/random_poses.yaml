experiments: {intrinsic: {poses: {random: 1e9}}}
