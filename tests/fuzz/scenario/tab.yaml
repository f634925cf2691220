	duration: 3
