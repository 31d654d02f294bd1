title: ÿşÀ€
