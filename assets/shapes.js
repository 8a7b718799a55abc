/* Move a drawn figure's layout shapes at once: window.selfcauseShapes.move(graphId, edits).
 *
 * Explore's time slider moves the robot's triangles (path shapes) and the time series' cursor (a
 * line shape) dozens of times a second. Plotly has no call that moves a shape without recomputing
 * every trace: Plotly.relayout and Plotly.react both take 60-100 ms per graph there, for a shape.
 * This sets the SVG path of each drawn shape the way plotly draws it (pixel = axis offset + the
 * axis's r2p of the value, or the plot area's fraction for paper references), and the values in
 * the figure the graph holds (its layout and plotly's full layout), so that any later redraw draws
 * the shape where it now is. Whatever it cannot do that way (an axis that is not linear, a shape
 * not drawn yet) goes through Plotly.relayout.
 *
 * edits: {shapeIndex: {path: "M x,y L x,y ... Z"} or {x0: .., x1: ..}, ...}, in data units.
 */
(function () {
    'use strict';

    function toPixels(gd, ref, vertical) {
        const full = gd._fullLayout, size = full._size;
        if (ref === 'paper') {
            return vertical ? function (v) { return size.t + size.h * (1 - v); }
                            : function (v) { return size.l + size.w * v; };
        }
        const axis = full[(vertical ? 'yaxis' : 'xaxis') + String(ref).slice(1)];
        if (!axis || axis.type !== 'linear' || typeof axis.r2p !== 'function') { return null; }
        return function (v) { return axis._offset + axis.r2p(v); };
    }

    const NUMBER = '(-?(?:\\d+\\.?\\d*|\\.\\d+)(?:[eE][-+]?\\d+)?)';
    const PAIR = new RegExp(NUMBER + ',' + NUMBER, 'g');

    function drawnPath(gd, shape, edit) {
        const x = toPixels(gd, shape.xref, false), y = toPixels(gd, shape.yref, true);
        if (!x || !y) { return null; }
        if (shape.type === 'path' && typeof edit.path === 'string' && /^[MLZ0-9eE.,\s+-]*$/.test(edit.path)) {
            return edit.path.replace(PAIR, function (_, a, b) {
                return x(Number(a)).toFixed(2) + ',' + y(Number(b)).toFixed(2);
            });
        }
        if (shape.type === 'line' && !('path' in edit)) {
            const x0 = 'x0' in edit ? edit.x0 : shape.x0, x1 = 'x1' in edit ? edit.x1 : shape.x1;
            const y0 = 'y0' in edit ? edit.y0 : shape.y0, y1 = 'y1' in edit ? edit.y1 : shape.y1;
            return 'M' + x(x0).toFixed(2) + ',' + y(y0).toFixed(2) + 'L' + x(x1).toFixed(2) + ',' +
                y(y1).toFixed(2);
        }
        return null;
    }

    function moveDrawn(gd, edits) {
        const full = gd._fullLayout, input = gd.layout;
        if (!full || !full.shapes || !input || !input.shapes) { return false; }
        const plan = [];
        for (const key of Object.keys(edits)) {
            const i = Number(key), shape = full.shapes[i], edit = edits[key];
            const element = gd.querySelector('.shapelayer path[data-index="' + i + '"]');
            if (!shape || !input.shapes[i] || !element) { return false; }
            const d = drawnPath(gd, shape, edit);
            if (d === null) { return false; }
            plan.push([element, d, shape, input.shapes[i], edit]);
        }
        for (const [element, d, shape, given, edit] of plan) {
            element.setAttribute('d', d);
            Object.assign(shape, edit);
            Object.assign(given, edit);
        }
        return true;
    }

    function move(graphId, edits) {
        const gd = document.querySelector('#' + graphId + ' .js-plotly-plot');
        if (!gd || !gd._fullLayout || !edits) { return false; }
        if (moveDrawn(gd, edits)) { return true; }
        if (!window.Plotly) { return false; }
        const update = {};
        for (const key of Object.keys(edits)) {
            for (const name of Object.keys(edits[key])) {
                update['shapes[' + key + '].' + name] = edits[key][name];
            }
        }
        window.Plotly.relayout(gd, update);
        return true;
    }

    window.selfcauseShapes = {move: move};
}());
