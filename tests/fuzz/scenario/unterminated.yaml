name: "unterminated
duration: 3
