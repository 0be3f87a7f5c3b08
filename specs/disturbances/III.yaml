name: III
type: III
trigger: after_insert
description: pull a previously inserted part off its shaft and drop it on the table
displacement_m: [0.08, 0.14]
