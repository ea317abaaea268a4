# Phrasing tables that turn Bandai Namco (content, style) labels into natural captions.
# A caption = template with {subject}, {action} and {manner} filled from these tables; several
# phrasings per content and per style, so the text encoder learns words, not label ids.
# "left"/"right" are swapped in the captions of mirrored clips.
templates:
  - "{subject} {action} {manner}"
  - "{subject} {manner_adverb} {action}"
  - "{styled_subject} {action}"
  - "{subject} {action}"
subjects: ["a person", "someone", "a man", "a figure", "the person"]
contents:
  walk: ["walks forward", "walks ahead", "walks straight ahead", "takes a few steps forward"]
  run: ["runs forward", "jogs ahead", "runs straight ahead"]
  dash: ["dashes forward", "sprints ahead", "runs fast forward"]
  walk-back: ["walks backwards", "steps backward", "walks back"]
  walk-left: ["walks to the left", "steps sideways to the left", "moves to the left"]
  walk-right: ["walks to the right", "steps sideways to the right", "moves to the right"]
  walk-turn-left: ["walks and turns left", "walks forward then turns to the left", "turns left while walking"]
  walk-turn-right: ["walks and turns right", "walks forward then turns to the right", "turns right while walking"]
  bow: ["bows", "bows politely", "takes a bow"]
  bye: ["waves goodbye", "says goodbye with a wave"]
  byebye: ["waves goodbye with both hands", "waves bye bye"]
  guide: ["gestures to guide someone", "points the way with an arm", "shows the way"]
  respond: ["responds with a gesture", "answers with a nod and a gesture"]
  call: ["calls someone over", "beckons someone to come"]
  punch: ["throws a punch", "punches forward", "strikes with a fist"]
  kick: ["kicks", "kicks forward", "throws a kick"]
  slash: ["slashes with a sword", "swings a blade", "makes a slashing attack"]
  dance-long: ["dances", "performs a long dance", "dances energetically"]
  dance-short: ["dances briefly", "does a short dance", "dances"]
  wave-both-hands: ["waves both hands", "waves with both arms", "waves both hands in the air"]
  wave-left-hand: ["waves the left hand", "waves with the left arm"]
  wave-right-hand: ["waves the right hand", "waves with the right arm"]
  raise-up-both-hands: ["raises both hands", "lifts both arms up", "puts both hands up"]
  raise-up-left-hand: ["raises the left hand", "lifts the left arm up"]
  raise-up-right-hand: ["raises the right hand", "lifts the right arm up"]
styles:
  normal: {manner: ["", "normally", "in a normal way"], adverb: ["calmly", ""], subject: ["a person", "someone"]}
  happy: {manner: ["happily", "in a happy way", "cheerfully"], adverb: ["happily", "joyfully"], subject: ["a happy person", "a cheerful person"]}
  sad: {manner: ["sadly", "in a sad way", "gloomily"], adverb: ["sadly", "sorrowfully"], subject: ["a sad person", "an unhappy person"]}
  angry: {manner: ["angrily", "in an angry way", "furiously"], adverb: ["angrily"], subject: ["an angry person", "a furious person"]}
  proud: {manner: ["proudly", "in a proud way", "with pride"], adverb: ["proudly"], subject: ["a proud person", "a confident person"]}
  not-confident: {manner: ["timidly", "without confidence", "in an unsure way"], adverb: ["hesitantly", "timidly"], subject: ["a shy person", "an insecure person"]}
  masculinity: {manner: ["in a masculine way", "boldly"], adverb: ["boldly"], subject: ["a masculine person", "a macho man"]}
  masculine: {manner: ["in a masculine way", "boldly"], adverb: ["boldly"], subject: ["a masculine person", "a macho man"]}
  feminine: {manner: ["in a feminine way", "gracefully"], adverb: ["gracefully", "elegantly"], subject: ["a feminine person", "a graceful woman"]}
  childish: {manner: ["like a child", "in a childish way", "playfully"], adverb: ["playfully"], subject: ["a child", "a playful kid"]}
  youthful: {manner: ["in a youthful way", "energetically"], adverb: ["briskly", "energetically"], subject: ["a young person", "a youthful person"]}
  old: {manner: ["like an old person", "slowly", "stiffly"], adverb: ["slowly"], subject: ["an old person", "an elderly person"]}
  elderly: {manner: ["like an elderly person", "slowly", "stiffly"], adverb: ["slowly"], subject: ["an elderly person", "an old man"]}
  tired: {manner: ["tiredly", "in a tired way", "wearily"], adverb: ["wearily"], subject: ["a tired person", "a weary person"]}
  exhausted: {manner: ["in an exhausted way", "wearily", "with exhaustion"], adverb: ["wearily", "heavily"], subject: ["an exhausted person", "a worn out person"]}
  active: {manner: ["actively", "energetically", "in a lively way"], adverb: ["energetically", "briskly"], subject: ["an energetic person", "a lively person"]}
  musical: {manner: ["like in a musical", "theatrically", "rhythmically"], adverb: ["theatrically"], subject: ["a theatrical performer", "a musical actor"]}
  giant: {manner: ["like a giant", "heavily", "with heavy steps"], adverb: ["heavily"], subject: ["a giant", "a huge heavy person"]}
  chimpira: {manner: ["like a thug", "in a swaggering way", "with a swagger"], adverb: ["arrogantly"], subject: ["a thug", "a hoodlum"]}
