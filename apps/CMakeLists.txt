# apps: one small main per executable
