name: "ÿþ"
duration: 1
