# Stage rules: edges (see CONTRIBUTING.md).
