// End-of-chapter quizzes for the GAE Explained book.
//
// Markup, written by hand in the chapters (no blank lines inside, so Markdown leaves it alone):
//
//   <div class="quiz" data-answer="1">             data-answer: 0-based index of the right option
//     <p class="quiz-q">Question?</p>
//     <button type="button" class="quiz-opt">First option</button>
//     <button type="button" class="quiz-opt">Second option</button>   (3–4 options)
//     <p class="quiz-explain" hidden>Why the right option is right.</p>
//   </div>
//
// This script labels the options A, B, C…, puts the explanation in a polite live region, and on
// the first answer marks the chosen and the correct options, announces the verdict and shows the
// explanation. "Try again" clears it. Plain buttons keep it keyboard-accessible (Tab, Enter,
// Space); ArrowUp/ArrowDown also move between options. Running it twice is harmless.
(function () {
  "use strict";

  var LETTERS = "ABCDEFGH";
  var counter = 0;

  function el(tag, className, text) {
    var node = document.createElement(tag);
    if (className) node.className = className;
    if (text) node.textContent = text;
    return node;
  }

  // Move the option's own content into one span, so the flex layout sees two items (letter,
  // text) rather than one per text node and <sub>.
  function wrapContent(button) {
    var text = el("span", "quiz-text");
    while (button.firstChild) text.appendChild(button.firstChild);
    button.appendChild(text);
    return text;
  }

  function setup(quiz) {
    if (quiz.getAttribute("data-quiz-ready") === "1") return;
    var options = Array.prototype.slice.call(quiz.querySelectorAll(".quiz-opt"));
    var answer = parseInt(quiz.getAttribute("data-answer"), 10);
    if (!(answer >= 0 && answer < options.length)) {
      console.warn("quiz: data-answer is not the index of one of its options", quiz);
      return;
    }
    quiz.setAttribute("data-quiz-ready", "1");
    counter += 1;

    // The question labels the group, so screen readers announce it on entering the options.
    var question = quiz.querySelector(".quiz-q");
    quiz.setAttribute("role", "group");
    if (question) {
      if (!question.id) question.id = "quiz-q-" + counter;
      quiz.setAttribute("aria-labelledby", question.id);
    }

    options.forEach(function (button, i) {
      button.type = "button";
      button.setAttribute("aria-pressed", "false");
      wrapContent(button);
      var letter = el("span", "quiz-letter", LETTERS.charAt(i));
      letter.setAttribute("aria-hidden", "true");
      button.insertBefore(letter, button.firstChild);
      button.addEventListener("click", function () { choose(i); });
      button.addEventListener("keydown", function (event) { step(event, i); });
    });

    // Verdict and explanation live together in one atomic live region: both are read out.
    var live = el("div", "quiz-feedback");
    live.setAttribute("role", "status");
    live.setAttribute("aria-live", "polite");
    live.setAttribute("aria-atomic", "true");
    var verdict = el("p", "quiz-verdict");
    live.appendChild(verdict);
    var explain = quiz.querySelector(".quiz-explain");
    if (explain) {
      explain.hidden = true;
      live.appendChild(explain);
    }
    quiz.appendChild(live);

    var retry = el("button", "quiz-retry", "Try again");
    retry.type = "button";
    retry.hidden = true;
    retry.addEventListener("click", reset);
    quiz.appendChild(retry);

    function choose(i) {
      if (quiz.classList.contains("quiz-answered")) return;
      quiz.classList.add("quiz-answered");
      options.forEach(function (button, j) {
        button.setAttribute("aria-disabled", "true");
        button.setAttribute("aria-pressed", j === i ? "true" : "false");
        if (j === answer) button.classList.add("quiz-correct");
        if (j === i && i !== answer) button.classList.add("quiz-wrong");
      });
      verdict.textContent = i === answer
        ? "Correct: " + LETTERS.charAt(i) + "."
        : "Not quite: you chose " + LETTERS.charAt(i) + ". The answer is " +
          LETTERS.charAt(answer) + ".";
      // Sighted readers see the marked option; screen readers also hear its text.
      var spoken = el("span", "quiz-sr",
        " " + options[answer].querySelector(".quiz-text").textContent.trim());
      if (i !== answer) verdict.appendChild(spoken);
      verdict.className = "quiz-verdict " + (i === answer ? "is-correct" : "is-wrong");
      if (explain) explain.hidden = false;
      retry.hidden = false;
    }

    function reset() {
      quiz.classList.remove("quiz-answered");
      options.forEach(function (button) {
        button.removeAttribute("aria-disabled");
        button.setAttribute("aria-pressed", "false");
        button.classList.remove("quiz-correct", "quiz-wrong");
      });
      verdict.textContent = "";
      verdict.className = "quiz-verdict";
      if (explain) explain.hidden = true;
      retry.hidden = true;
      options[0].focus();
    }

    function step(event, i) {
      var delta = { ArrowDown: 1, ArrowUp: -1 }[event.key];
      if (!delta) return;
      event.preventDefault(); // the arrows would otherwise scroll the page
      options[(i + delta + options.length) % options.length].focus();
    }
  }

  function setupAll() {
    Array.prototype.forEach.call(document.querySelectorAll(".quiz"), setup);
  }

  if (document.readyState === "loading") {
    document.addEventListener("DOMContentLoaded", setupAll);
  } else {
    setupAll();
  }
})();
