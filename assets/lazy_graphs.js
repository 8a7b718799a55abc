/* Figures far below the first screen are drawn only as the reader scrolls toward them.
 *
 * window.selfcauseWhenNear(attribute, margin, mark) calls mark(el) once for every element with that
 * attribute, when it comes within `margin` of the viewport (an IntersectionObserver rootMargin; at once
 * without IntersectionObserver); Dash renders a page after these scripts run, and again on every page
 * switch, so new elements are watched as they appear. assets/paper_lazy.js uses it for Paper figures.
 *
 * Here: pages/_analysis_common.py's LazyGraph puts its graph in a div with data-lazy-seen="STORE" and
 * keeps the figure in a dcc.Store. Half a screen ahead, STORE's data is set to 1
 * (dash_clientside.set_props) and the div marked data-lazy-shown; a clientside callback gives the
 * graph its figure from then on, so it is drawn before it is scrolled to. Lesions' lesioned time
 * series is 1.8 screens down at 1280x800 (in turns: a first load 115 ms sooner, a switch 250 ms).
 */
(function () {
    'use strict';

    window.selfcauseWhenNear = function (attribute, margin, mark) {
        const observer = 'IntersectionObserver' in window ? new IntersectionObserver(function (entries) {
            entries.forEach(function (entry) {
                if (entry.isIntersecting) {
                    mark(entry.target);
                    observer.unobserve(entry.target);
                }
            });
        }, {rootMargin: margin}) : null;
        const seen = '__watched_' + attribute;

        function watch() {
            const found = document.querySelectorAll('[' + attribute + ']');
            for (let i = 0; i < found.length; i++) {
                const el = found[i];
                if (el[seen]) { continue; }
                el[seen] = true;
                if (observer) { observer.observe(el); } else { mark(el); }
            }
        }

        new MutationObserver(watch).observe(document.documentElement, {childList: true, subtree: true});
        watch();
    };

    window.selfcauseWhenNear('data-lazy-seen', '50% 0px', function (el) {
        const store = el.getAttribute('data-lazy-seen');
        if (!store || el.hasAttribute('data-lazy-shown') || !window.dash_clientside
                || !window.dash_clientside.set_props) {
            return;
        }
        el.setAttribute('data-lazy-shown', '');
        window.dash_clientside.set_props(store, {data: 1});
    });
})();
