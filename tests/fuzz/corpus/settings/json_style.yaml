%YAML:1.0
Camera.fx: [1, 2]
Camera.fy: { a: 1 }
Camera.cx: "367.215"
Camera.cy: .nan
Camera.width: 752.5
Camera.height: -480
Entropy.mode: veto
Saliency.floor: 300
