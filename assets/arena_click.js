/* Explore: a click on the arena puts one light there (pages/explore.py).
 *
 * Plotly reports clicks only on a trace under the pointer, so this listens to the page instead: a
 * click on the arena's plotting area (plotly's drag rectangle, over every trace) is turned into
 * arena coordinates with the drawn axes, and stored in the ex-click Store, from which a clientside
 * callback sets the light's x and y. Plotly answers a click that did not drag with a click event
 * of its own besides the browser's: the second of two at the same point is dropped.
 */
(function () {
    'use strict';

    let last = {x: NaN, y: NaN, at: -Infinity};

    document.addEventListener('click', function (event) {
        const target = event.target;
        if (!target || !target.closest || !target.classList.contains('nsewdrag')) { return; }
        const gd = target.closest('#ex-arena .js-plotly-plot');
        const clientside = window.dash_clientside;
        if (!gd || !gd._fullLayout || !clientside || !clientside.set_props) { return; }
        const xa = gd._fullLayout.xaxis, ya = gd._fullLayout.yaxis, box = target.getBoundingClientRect();
        const point = {x: xa.p2d(event.clientX - box.left), y: ya.p2d(event.clientY - box.top)};
        if (!Number.isFinite(point.x) || !Number.isFinite(point.y)) { return; }
        const now = performance.now();
        if (now - last.at < 400 && point.x === last.x && point.y === last.y) { return; }
        last = {x: point.x, y: point.y, at: now};
        clientside.set_props('ex-click', {data: point});
    });
}());
