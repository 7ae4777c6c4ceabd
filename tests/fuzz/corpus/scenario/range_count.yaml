sweep: {axes: [{key: fluxgates.noise_nT, range: {from: 0.1, to: 10, count: 1000000000}}]}
