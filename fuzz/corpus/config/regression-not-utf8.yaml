model:
  learned_model_file: "mÿ.json"
