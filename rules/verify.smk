# Stage rules: verify (see CONTRIBUTING.md).
