/* The lesson: ← and → step (the page's back and next links), unless a text box has the focus. */
(function () {
    'use strict';
    document.addEventListener('keydown', function (event) {
        if (event.altKey || event.ctrlKey || event.metaKey || event.isComposing) { return; }
        const target = event.target;
        if (target instanceof HTMLInputElement || target instanceof HTMLTextAreaElement
                || (target && target.isContentEditable)) { return; }
        const id = {ArrowLeft: 'ls-prev', ArrowRight: 'ls-next'}[event.key];
        const link = id && document.getElementById(id);
        if (!link || link.classList.contains('disabled')) { return; }
        event.preventDefault();
        link.click();
    });
}());
