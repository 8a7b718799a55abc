'use strict';
// plotly.js with the traces selfcause draws: scatter (always in the core), bar, box and heatmap.
// A trace type missing here would be drawn as a scatter: tests/browser/test_plotly_bundle.py checks
// every figure of every page against this list.
var Plotly = require('plotly.js/lib/core');

Plotly.register([require('plotly.js/lib/bar'), require('plotly.js/lib/box'), require('plotly.js/lib/heatmap')]);

module.exports = Plotly;
