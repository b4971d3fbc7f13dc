# A monitor whose succeed_if condition keeps state between ticks (cut_through waits for the board
# contact to last dwell_s): each time the monitor starts, the condition starts afresh.
name: monitor_dwell
tick_hz: 100
inputs: [target]
root:
  monitor:
    name: cut
    succeed_if: [{cut_through: {dwell_s: 0.05}}]
    child:
      fake_cut: {ticks: 1000}
