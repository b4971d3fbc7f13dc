# expect: 6:7 'timeout' is missing required field 'seconds'
# expect: 8:7 skill 'fake_press' is missing required parameter 'depth_m'
name: missing_parameter
root:
  sequence:
    - timeout:
        child: {wait: 1.0}
    - fake_press: {name: cut}
