name: x
duration: [1, 2
