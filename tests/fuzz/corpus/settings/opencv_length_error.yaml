%YAML:1.
{ :