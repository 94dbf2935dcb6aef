%FOO ô€€ bar
