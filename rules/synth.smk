# Stage rules: synth (see CONTRIBUTING.md).
