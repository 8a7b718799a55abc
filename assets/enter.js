/* Enter applies a typed value, everywhere.
 *
 * dcc.Input boxes with debounce=True already apply on Enter (and the others as they are typed).
 * A Dash 4 dcc.Slider's own number box applies only when it loses focus (its onBlur), so Enter in
 * one does what leaving it does, and the box keeps the focus so typing can go on. (That box clamps
 * what is typed to the slider's range, so the pages' sliders have it off and a dcc.Input beside
 * them instead, pages/_slider.py; this is for any slider that keeps its own.)
 */
(function () {
    'use strict';
    document.addEventListener('keydown', function (event) {
        const box = event.target;
        if (event.key !== 'Enter' || event.isComposing || !(box instanceof HTMLInputElement)
                || !box.classList.contains('dash-range-slider-input')) {
            return;
        }
        event.preventDefault();
        // the slider's own commit (it snaps to its step and bounds, sets its value) is its React
        // onBlur, which React runs for a focusout event: sent alone, the box keeps the focus, and
        // the browser does not restyle the page twice (a blur and a focus) before the request
        box.dispatchEvent(new FocusEvent('focusout', {bubbles: true, relatedTarget: null}));
    }, true);
}());
