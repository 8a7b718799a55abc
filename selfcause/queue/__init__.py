"""The background job queue: a JSON-only diskcache store, job records, the worker that runs them."""
