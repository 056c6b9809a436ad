# Redocly CLI lint settings for api/openapi.yaml (tests/CMakeLists.txt: api_openapi_lint).
# The recommended rule set, with these exceptions:
extends:
  - recommended
rules:
  # The project has no licence to name yet; add `info.license` once it has one.
  info-license: off
  # GET /api/health, /api/version and /api/openapi.yaml take no input and need no token, so they
  # have no 4xx to document (their `default` response covers 5xx). Every other operation lists
  # its 4xx responses.
  operation-4xx-response: off
  # The schemas in api/schemas/ are JSON Schema draft 7 files with relative "$id"s (the server
  # embeds them and valijson resolves "$ref": "gains.json" by file name). Redocly's example
  # validator cannot resolve those relative ids ("can't resolve reference terrain.json from id
  # session_config.json") and misreads additionalProperties next to if/then. Every example in
  # openapi.yaml and in the schema files is validated instead by
  # tests/server/openapi_check_test.py with jsonschema's Draft7Validator.
  no-invalid-media-type-examples: off
  no-invalid-schema-examples: off
  # Draft 7 conditionals ("if": …, "then": {"required": ["speed"]}) require properties that the
  # enclosing schema defines; this rule looks at the "then" schema alone and reports them as
  # undefined.
  no-required-schema-properties-undefined: off
