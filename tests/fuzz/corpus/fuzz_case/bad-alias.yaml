x: &a [1, 2]
y: *a
---
duration: 1
