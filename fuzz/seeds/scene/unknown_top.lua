return { camra = {} }
