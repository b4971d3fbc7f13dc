# expect: 7:3 unknown controller setting 'hic_stifness_N_m' (hint: settings of hic go in its own mapping: did you mean 'stiffness_N_m' in hic: {...}?)
# expect: 8:9 unknown setting 'controller.lic.stifness_N_m' (hint: did you mean 'stiffness_N_m'?)
# expect: 9:1 unknown top-level field 'scen' (hint: did you mean 'scene'?)
name: unknown_controller_setting
controller:
  mode: hic
  hic_stifness_N_m: 2500
  lic: {stifness_N_m: 2500}
scen: table
root: succeed
