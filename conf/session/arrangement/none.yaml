# No arrangement prior: cell naming without it (docs/method.md#arrangement-prior).
