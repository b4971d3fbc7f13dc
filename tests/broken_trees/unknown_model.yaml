# expect: 8:36 parameter 'model' of 'saw': unknown model 'cutting/nonexistent' (no skills/cutting/models/nonexistent_position.npz, skills/cutting/models/nonexistent_stiffness.npz) (hint: available cutting models: cutting/carrot_saw,
# expect: 9:38 parameter 'model' of 'slice': model names are TASK/NAME, got 'slice' (hint: e.g. cutting/slice (or auto))
name: unknown_model
inputs: [target]
root:
  selector:
    - saw: {target: target, model: auto}
    - saw: {target: target, model: cutting/nonexistent}
    - slice: {target: target, model: slice}
    - slice: {target: target, model: cutting/potato_slice}
