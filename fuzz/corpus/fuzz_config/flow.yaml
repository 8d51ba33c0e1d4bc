{a: [1, 2.5, -3e2, .inf, .nan], b: {c: {d: [x, {e: f}]}}, g: null, h: ~}
