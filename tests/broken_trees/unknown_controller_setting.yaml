# expect: 4:25 unknown controller setting 'hic_stifness_N_m' (hint: did you mean 'hic_stiffness_N_m'?)
# expect: 5:1 unknown top-level field 'scen' (hint: did you mean 'scene'?)
name: unknown_controller_setting
controller: {mode: hic, hic_stifness_N_m: 2500}
scen: table
root: succeed
