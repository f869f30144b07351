urdf: [a.urdf
base_link: base
