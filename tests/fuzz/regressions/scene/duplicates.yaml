title: a
title: b
sky: {zenith: [1, 1, 1], zenith: [2, 2, 2]}
