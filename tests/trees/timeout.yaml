# Run-clock decorators: timeout and wait measure simulated time, not wall time.
name: timeout
tick_hz: 50
root:
  selector:
    - timeout:
        seconds: 0.5
        child: {fake_cut: {ticks: 1000}}
    - sequence:
        - wait: 0.1
        - succeed: {name: fallback_done}
