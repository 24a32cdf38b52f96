# Examples for the planner's embedding stage (flexifly.assistant.planning.embedding), one line per group.
# spans: the word the rules planner knows -> what people say instead. The lexicon's own synonyms of objects,
# payloads, state objects, furniture and task verbs are examples too (added by the code); the floor plan's item
# names are added per space. A span of a command is read as the word of its nearest example when it is close.
# tasks: whole commands per task class, for commands the tables make nothing of (they become a question).
spans:
  give me: [gimme, gimmie, "pass me", "hand me", "chuck me", "toss me", "let me have", "lemme have"]
  pills: [tablets, capsules, lozenges, antibiotics, antihistamines, "cough syrup", "eye drops", insulin, "heart tablets", "cough medicine", "cold medicine", "blood pressure pills", "sleeping pills", "allergy pills", "hay fever tablets", "water tablets", "cold and flu tablets", "throat sweets", "nasal spray", "pain relief", "something for my headache"]
  snack: [sandwich, "something to eat", nibbles, munchies, grub, "bite to eat", cake, yoghurt, "protein bar", pretzels, popcorn, muffin, flapjack, croissant, bagel, doughnut, brownie, pastry, crackers, "cereal bar", "energy bar", "piece of fruit", grapes, orange, cheese, "bag of crisps", "packet of crisps", "chocolate bar", "bag of sweets", "jam tart", "sausage roll", "cheese sandwich", "bowl of cereal", "slice of cake", "digestive biscuits"]
  water: ["something to drink", beverage, "glass of water", juice, lemonade, squash, refreshment, "cup of water", soda, "fizzy drink", milk, "bottle of water", "glass of juice", "can of coke", "cold drink", "sparkling water", "fizzy water"]
  poison: ["mouse bait", "slug pellets", "ant bait", "roach bait", "rat traps", "mouse poison"]
  seeds: ["bird food", "grass seed", "flower seeds", sow]
  hob: ["gas ring", "gas rings", "hob rings", "hot plates", cooktop, "gas hob", "induction hob", "electric rings"]
  remote: ["telly remote", zapper, "tv clicker", "tv remote", "telly clicker", "tv control", "channel changer", "remote thingy"]
  phone: ["mobile phone", blower, "cell phone", handset, "my mobile", "smart phone"]
  keys: [keyfob, "key fob", "house key", "front door key", "door keys", "house keys", "bunch of keys", "spare key"]
  glasses: [readers, bifocals, shades, "reading specs"]
  laptop: [notebook, chromebook, "work computer"]
  headphones: [headset, "ear buds", cans, "noise cancelling headphones"]
  wallet: ["card holder", "coin purse", "money clip"]
  bag: ["gym bag", "shopping bag", "tote bag", "sports bag", "laptop bag"]
  shoes: ["running shoes", "football boots", "house shoes", "work boots"]
  jacket: ["dressing gown", "rain jacket", "winter coat", bathrobe, "body warmer"]
  charger: ["phone charger", "charging lead", "usb cable", "power lead"]
  medicine: [medication, "my prescription"]
  sofa: [settee, loveseat, "chaise longue", futon, divan, lounger]
  chair: [recliner, "rocking chair", "office chair", beanbag, "dining chair"]
  counter: [worktop, "work surface", "kitchen top"]
  heater: ["electric fire", "gas fire", "space heater", "storage heater", "fan heater", "electric heater", "central heating"]
  fridge: [icebox, "fridge freezer"]
  bed: [mattress, bunk, cot]
  food: [dinner, supper, lunch, breakfast, stew, soup, casserole, roast, curry, "the cooking"]
tasks:
  id: ["where is my thing", "help me find something I lost", "I can't find it anywhere", "have you seen it", "look for my stuff", "it has gone missing", "any idea where it went", "help me track it down", "I put it down somewhere", "it has disappeared again"]
  sense: ["where is a good place to sit", "find me a nice spot", "which seat should I take", "where should I put it", "somewhere comfy to read", "a good spot for a nap", "where can I work in peace", "find me somewhere to relax"]
  state: ["is it still on", "did I leave it running", "check if it is switched on", "is everything off at home", "is everything switched off", "did I forget to turn it off", "is anything still running"]
  surveillance: ["look after the house while I'm out", "keep an eye on things", "watch the place for me", "tell me if anything happens", "guard the house", "mind the house", "keep the flat safe", "let me know if something happens", "look out for trouble", "guard the place tonight"]
  actuation: ["bring me something", "give me that", "I need something brought over", "can you get me stuff", "hand it over", "I'm hungry", "my stomach is rumbling", "I could eat something", "I could do with a drink", "I need my medicine", "I could use something to eat", "I'd love a drink", "bring something over"]
