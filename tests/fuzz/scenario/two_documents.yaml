duration: 5
name: x
---
duration: 6
