# Per-object parameters, merged in by --object fragile
description: a soft object that must not be pressed hard
params: {force_limit_N: 25}
