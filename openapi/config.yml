# openapi-python-client settings for the generated SDK (see openapi/generate.py).
project_name_override: xrl-explain-client
package_name_override: xrl_explain_client
# No formatter hooks: the output then depends on openapi-python-client's version alone.
post_hooks: []
