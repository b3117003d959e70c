# Stage rules: segment (see CONTRIBUTING.md).
