# A config with every YAML shape the readers meet.
name: fluorescent
frames: 3
seed: 12345
enabled: true
scale: 0.5
size: [64, 48]
names: [a, b, c]
single: word
anchors: {base: &b {x: 1, y: 2}, copy: *b}
lights:
  - {kind: tube, power_w: 36, flicker: {hz: 100, depth: 0.3}}
  - kind: bulb
    power_w: 60
text: |
  multi
  line
quoted: "a: b"
empty:
