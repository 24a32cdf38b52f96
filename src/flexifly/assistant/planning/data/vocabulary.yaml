# Vocabulary tables of the planners, as data: one line per synonym group (issue 22: "every vocabulary table in the
# lexicon stored as data"). Loaded by flexifly.assistant.planning.lexicon; other layers read them from there
# (lexicon.SEAT_LABELS, lexicon.SPILL_SURFACES), not from copies of their own.

# words that carry no request of their own ("please can you ..."): skipped before a clause's first content word
polite: [please, can, could, would, will, you, hey, hi, ok, okay, kindly, i, want, need, go, and, so, now, quickly,
  just, to, also, then, help, drone, flexifly, robot, assistant, may, like, we, well, um, uh, first]

# an answer by position ("the second"); last: the last option
ordinals: {first: 1, second: 2, third: 3, fourth: 4, fifth: 5, sixth: 6, seventh: 7, eighth: 8, last: -1}

# the options of "What should I bring?" (a delivery that named nothing): what the option says, the command it is
payload_question: "What should I bring?"
payload_examples:
  - [your medicine, "bring me my medicine"]
  - [a snack, "bring me a snack"]
  - [some water, "bring me some water"]

# what a person suffers from: they want the place with less of it ("the sun is in my eyes" -> "glare"), whatever
# negator is near ("less glare" is still the darker place): word -> [modality, decision]
aversions: {glare: [light, minimum], draught: [temperature, maximum], draft: [temperature, maximum],
            harsh: [light, minimum], blinding: [light, minimum], stifling: [co2, minimum], squint: [light, minimum],
            squinting: [light, minimum], dazzle: [light, minimum], dazzling: [light, minimum],
            suffocating: [co2, minimum]}

# words of pain: a criterion they are said of is what the person suffers from ("my eyes hurt from the light": less
# light), as an aversion is
pain_words: [hurt, hurts, hurting, sore, ache, aches, aching, sting, stinging, painful, pain, itchy, watering]

# what the drone cannot do, asked as an imperative ("book a taxi", "make me a coffee", "call my mum"): refused with
# the job named, unless the request is conditional ("call me if the stove is on" is a watch)
imperative_jobs:
  "book, order or buy things": [book, order, buy, reserve, purchase]
  "cook, bake or make food and drinks (the drone only drops what its station loads)": [make, cook, bake, brew, prepare, microwave]
  "clean or tidy up": [clean, hoover, vacuum, tidy, mop, sweep, wash, wipe, dust, polish, iron]
  "call or message people": [call, ring, text, email, message, facetime, skype]
  "play music, films or games": [play, sing, stream]

# a watched reading that falls or rises ("tell me if the temperature drops below 18"): which way it is watched
falling_words: [drop, drops, dropping, fall, falls, falling, dip, dips, below, under, lower, decrease, decreases, sinks]
rising_words: [rise, rises, rising, climb, climbs, above, over, exceed, exceeds, increase, increases, spike, spikes]

# emoji said among words ("where's my 📱", "🔥 in the kitchen!"): the word they stand for. A command of emoji only
# is still "no words" (refusals.validate_command reads the command before this)
emoji: {"📱": phone, "☎": phone, "🔑": keys, "🗝": keys, "👓": glasses, "🕶": sunglasses, "👛": purse, "👜": handbag,
        "🎒": backpack, "💻": laptop, "🎧": headphones, "⌚": watch, "☂": umbrella, "🌂": umbrella, "📚": book,
        "📖": book, "💊": pills, "💉": medicine, "🍪": cookie, "🍫": chocolate, "🍎": apple, "🍌": banana,
        "🥪": sandwich, "🍰": cake, "🧁": cake, "💧": water, "🥤": drink, "🚰": tap, "🔥": fire, "💨": smoke,
        "🌡": temperature, "💡": light, "☀": sun, "🌞": sun, "🌑": dark, "🥶": cold, "🥵": hot, "🐱": cat, "🐈": cat,
        "🐶": dog, "🐕": dog, "🐟": fish, "🐦": bird, "🌱": plant, "🪴": plant, "🌵": plant, "🐀": rat, "🐭": mouse,
        "🛋": sofa, "🪑": chair, "🛏": bed, "🚿": shower, "🛁": bath, "🍳": pan, "☕": coffee, "🍵": tea}

# "make sure the pasta doesn't burn" is a watch; "make sure the oven is off" a check now
ensure_words: [ensure, makesure]

# intensifiers of a complaint: "the air is so dry" wants the other way (unless negated: "not too bright")
complaint_intensifiers: [so, too, very, really, awfully, terribly, super, way]

# food a watch is about: watching it is watching for it to burn ("keep an eye on the dinner")
watched_food: [food, dinner, supper, lunch, breakfast, stew, soup, casserole, roast, curry, sauce, rice, pasta,
  toast, cooking, meal, porridge, milk, bacon, chips]

# words that ask for a reading after a delivery verb ("give me a reading of the temperature")
reading_words: [reading, readings, level, levels, value, values, figure, number, measurement]

# a clause after "while" about the person ("while I'm out", "while we sleep") is context, not a task
while_people: [i, we, you]

# --- the rules planner's word tables (moved from lexicon.py; names are the lexicon's, lower-case) ---
vague:
  ["appropriate", "best", "better", "comfortable", "comfy", "decent", "favorite", "favourite", "fine", "good",
   "great", "ideal", "lovely", "nice", "ok", "okay", "optimal", "perfect", "pleasant", "right", "suitable"]
negators:
  ["avoid", "avoiding", "away", "awayfrom", "fewest", "free", "lack", "lacking", "least", "less", "low", "lower",
   "lowest", "min", "minimal", "minimum", "never", "no", "nor", "not", "outof", "reduced", "un", "without"]
animals:
  ["cat", "dog", "fish", "bird", "hamster", "rabbit"]
people:
  ["anybody", "anyone", "baby", "boss", "boyfriend", "brother", "child", "children", "colleague", "coworker", "dad",
   "daughter", "everybody", "everyone", "father", "flatmate", "friend", "girlfriend", "grandfather", "grandma",
   "grandmother", "grandpa", "granny", "guest", "human", "husband", "intruder", "kid", "man", "mom", "mother",
   "mum", "partner", "people", "person", "roommate", "sister", "somebody", "someone", "son", "stranger", "teenager",
   "toddler", "visitor", "who", "wife", "woman",
   "grandad", "granddad", "gran", "nan", "nana", "nanna", "grandson", "granddaughter", "grandchild", "grandkid", "aunt",
   "auntie", "aunty", "uncle", "niece", "nephew", "cousin", "neighbour", "neighbor", "nanny", "babysitter", "carer",
   "nurse", "lodger", "housemate", "hubby", "missus", "fiance", "fiancee", "mate", "pal", "buddy", "postman",
   "courier", "burglar", "infant", "newborn", "twins"]
furniture:
  ["armchair", "balcony", "bathroom", "bed", "bedroom", "bench", "bookshelf", "cabinet", "carpet", "chair",
   "corner", "couch", "couchtable", "counter", "countertop", "cupboard", "desk", "door", "doorway", "floor",
   "fridge", "hallway", "kitchen", "nightstand", "office", "oven", "rug", "shelf", "sink", "sofa", "stool", "stove",
   "table", "wall", "window", "windowsill", "workbench",
   "flooritem"]  # lexicon.FLOOR_KIND_STAND_IN: a floor plan's own kind ("ottoman") while the rules read it
generic_place_words:
  ["anywhere", "area", "location", "part", "place", "position", "region", "room", "site", "somewhere", "spot",
   "zone"]
unsensed_states:
  ["alarm", "door", "garage", "gate", "lock", "locked", "shutter", "window"]
act_verbs:
  ["pop", "plonk", "chuck", "toss", "bung", "sow", "bring", "grab", "carry", "deliver", "deposit", "dispense", "distribute", "drop", "feed", "fetch", "get", "give", "hand",
   "lay", "leave", "pass", "place", "put", "scatter", "send", "set", "spread", "sprinkle", "take", "water"]
put_verbs:
  ["pop", "plonk", "bung", "deposit", "drop", "lay", "leave", "place", "put", "scatter", "set", "spread", "sprinkle"]
watch_verbs:
  ["babysit", "guard", "keepeye", "monitor", "observe", "supervise", "surveil", "watch"]
notify_verbs:
  ["alert", "beep", "buzz", "call", "holler", "inform", "message", "notify", "ping", "remind", "ring", "shout",
   "signal", "tell", "text",
   "wake", "warn"]
conditions:
  ["assoonas", "if", "incase", "once", "should", "until", "when", "whenever"]
ongoing:
  ["assoonas", "once", "until", "when", "whenever"]
changes:
  ["come", "comes", "get", "gets", "go", "goes", "start", "starts", "switch", "switches", "turn", "turns"]
needs:  # how a person says they need something the station can load ("I'm parched": water)
  thirsty: water
  parched: water
  dehydrated: water
  hungry: snack
  starving: snack
  peckish: snack
  famished: snack
  thirst: water
  hunger: snack
  headache: medicine  # "I've got a headache": something for it
  migraine: medicine
  toothache: medicine
  earache: medicine
  backache: medicine
body_parts:  # "my hands are cold": the person feels it (they want warmth), as "I'm cold"
  ["hand", "hands", "foot", "feet", "toe", "toes", "finger", "fingers", "nose", "skin", "lip", "lips", "throat",
   "ear", "ears", "leg", "legs", "back", "body", "mouth", "eye", "eyes", "head"]
imperative_watch_verbs:  # watch verbs only as the first word of a request ("mind the oven"; not "I don't mind")
  ["mind"]
consume_verbs:  # "something to eat": the payload that is eaten or drunk
  eat: snack
  munch: snack
  nibble: snack
  chew: snack
  snack: snack
  drink: water
  sip: water
lift_verbs:  # moving a thing the station did not load: the drone picks nothing up
  ["carry", "lift", "move"]
feeling:
  ["am", "feel", "feeling", "feels", "getting", "im"]
state_starts:
  ["am", "are", "arent", "check", "did", "do", "does", "has", "have", "is", "isnt", "was", "were", "whether"]
now_words:
  ["already", "currently", "left", "now", "right now", "still"]
state_words:
  ["closed", "dripping", "going", "leaking", "left", "lit", "locked", "off", "on", "open", "running", "shut",
   "unlocked", "working"]
wh:
  ["how", "what", "whats", "where", "wheres", "which", "who", "why"]
find_words:
  ["find", "locate", "look", "lose", "lost", "misplace", "misplaced", "missing", "search", "see", "seen", "track",
   "where", "wheres"]
conjunctions:
  ["after", "afterwards", "also", "and", "aswellas", "but", "plus", "then", "while"]
person_dest:
  ["dad", "everyone", "grandma", "grandpa", "her", "him", "me", "mom", "them", "us"]
determiners:
  ["a", "all", "an", "another", "any", "her", "his", "its", "more", "my", "of", "one", "our", "some", "that", "the",
   "their", "these", "this", "those", "your"]
prepositions:
  ["across", "around", "at", "behind", "beside", "by", "close", "for", "in", "inside", "into", "near", "nearby",
   "next", "on", "onto", "over", "to", "under", "where", "within"]
filler:
  ["ornot", "a", "about", "afternoon", "again", "all", "already", "also", "am", "an", "and", "any", "anything", "are",
   "around", "at", "be", "been", "being", "bit", "can", "check", "clue", "could", "currently", "did", "do", "does",
   "down", "evening", "find", "for", "from", "go", "greatest", "guess", "had", "has", "have", "here", "hey", "hi",
   "high", "highest", "i", "idea", "if", "im", "in", "is", "it", "it's", "just", "keep", "kindly", "know", "leave",
   "left", "let", "like", "little", "lot", "make", "max", "maximum", "may", "me", "might", "more", "morning",
   "most", "much", "must", "my", "need", "now", "of", "ok", "okay", "on", "one", "ones", "out", "overnight",
   "please", "put", "quickly", "really", "right", "see", "shall", "should", "so", "some", "something", "spot",
   "still", "stuff", "sure", "tell", "than", "thank", "thanks", "that", "the", "then", "there", "thing", "think",
   "this", "to", "today", "tomorrow", "tonight", "too", "top", "up", "very", "want", "was", "we", "were", "what",
   "when", "where", "whether", "which", "who", "will", "with", "wonder", "would", "you"]
references:
  ["it", "result", "same", "that", "there"]
absence:
  ["absent", "away", "disappear", "disappeared", "disappears", "gone", "leave", "leaves", "missing", "removed",
   "stolen", "taken", "vanish", "vanishes"]
appearance:
  ["appear", "appeared", "appears", "arrive", "arrives", "back", "come", "comes", "enter", "enters", "show",
   "shows", "turn", "turns", "up"]
common_words:
  ["after", "alone", "band", "bark", "beat", "bend", "best", "bet", "bit", "bold", "bone", "book", "boot", "born",
   "bread", "breakfast", "burn", "came", "camp", "cap", "chicken", "close", "closed", "coffee", "cold", "come",
   "comes", "computer", "cook", "cooking", "cool", "cost", "cry", "damp", "dark", "dear", "dinner", "door", "drink",
   "dry", "eight", "farm", "fear", "feat", "fight", "fill", "fire", "fit", "floor", "fold", "food", "fool", "foot",
   "form", "fry", "garden", "get", "goes", "going", "gold", "gone", "good", "guard", "hand", "harm", "hat", "hear",
   "heat", "height", "here", "hill", "hire", "hit", "hold", "home", "hood", "hook", "hot", "house", "hut", "joke",
   "just", "kettle", "key", "keys", "kill", "kiss", "kit", "kitchen", "lamp", "land", "last", "later", "lead",
   "leak", "lean", "lend", "let", "life", "light", "like", "link", "list", "lit", "look", "lost", "lunch", "map",
   "mark", "meal", "meat", "medicine", "mend", "met", "might", "milk", "mill", "mood", "moor", "most", "must",
   "near", "neat", "nest", "net", "night", "open", "pan", "park", "past", "pasta", "pet", "phone", "pill", "pink",
   "pit", "plan", "planet", "plant", "pool", "poor", "post", "pot", "ramp", "rest", "rice", "right", "roof", "room",
   "sand", "seat", "send", "set", "sight", "sink", "sit", "skill", "smoke", "snack", "soda", "sofa", "sold", "soup",
   "spill", "spoke", "stack", "stand", "still", "stone", "store", "storm", "stove", "stroke", "tap", "tea", "tend",
   "test", "thank", "there", "thing", "things", "think", "tight", "time", "tip", "toast", "told", "tone", "took",
   "tool", "top", "track", "treat", "try", "turn", "wand", "warm", "water", "wear", "weight", "went", "were",
   "west", "wet", "where", "while", "white", "whole", "will", "wink", "wire", "wit", "wood", "wool", "worm",
   "write", "year", "yet", "zone"]
measure_verbs:
  ["check", "get", "give", "measure", "read", "report", "show", "tell", "text", "message", "send", "ping"]
comparatives:
  ["best", "highest", "least", "less", "lowest", "max", "maximum", "min", "minimum", "more", "most", "worst"]
whole_space:
  ["apartment", "building", "everywhere", "flat", "home", "house", "space"]
vague_things:
  ["apartment", "building", "flat", "premises", "property", "household", "anything", "area", "away", "date", "day", "everything", "eye", "go", "going", "gone", "happen", "happening",
   "happens", "help", "home", "house", "it", "item", "lab", "laboratory", "nothing", "object", "odd", "office",
   "out", "place", "problem", "room", "something", "space", "strange", "stuff", "thing", "time", "trouble",
   "unusual", "usual", "weather", "weird", "while", "wrong"]
found_references:
  ["it", "one", "ones", "them", "these", "they", "those"]
here_words:
  ["along", "back", "here", "over", "please"]
carry_verbs:
  ["bring", "carry", "fetch", "get", "grab", "take"]
negations:
  ["never", "no", "not"]
running_words:
  ["flowing", "on", "run", "running", "runs"]
unsupported:
  "quiet": "sound"
  "noisy": "sound"
  "loud": "sound"
  "silent": "sound"
  "peaceful": "sound"
  "noise": "sound"
  "wifi": "radio signal"
  "signal": "radio signal"
  "radiation": "radiation"
  "radon": "radon"
  "windy": "air flow"
phrases:
  "gas ring": "hob"
  "gas rings": "hob"
  "gas hob": "hob"
  "gas burner": "burner"
  "gas fire": "heater"
  "watch tv": "relax"  # a purpose, not a watch ("somewhere to watch tv")
  "watch telly": "relax"
  "watch the tv": "relax"
  "watch a film": "relax"
  "watch a movie": "relax"
  "little one": "child"
  "little ones": "children"
  "guinea pig": "guineapig"
  "to chill": "to relax"  # "a place to chill": to rest, not a cold place
  "chill out": "relax"
  "or not": "ornot"
  "what time is it": "whattime"
  "what is the time": "whattime"
  "out of": "outof"
  "away from": "awayfrom"
  "far from": "awayfrom"
  "cell phone": "cellphone"
  "mobile phone": "mobilephone"
  "car keys": "carkey"
  "remote control": "remotecontrol"
  "tv remote": "tvremote"
  "water bottle": "waterbottle"
  "power bank": "powerbank"
  "reading glasses": "glasses"
  "rat poison": "ratpoison"
  "let me know": "notify"
  "let us know": "notify"
  "give me a shout": "notify"
  "send me a message": "notify"
  "keep an eye on": "keepeye"
  "keep an eye out for": "keepeye"
  "keep an eye out": "keepeye"
  "keep an ear out for": "keepeye"
  "keep an ear out": "keepeye"
  "stand guard over": "guard"
  "stand guard": "guard"
  "keep guard over": "guard"
  "keep an eye": "keepeye"
  "make sure": "makesure"
  "make certain": "makesure"
  "see to it that": "makesure"
  "do not let": "makesure not"
  "telly remote": "tvremote"
  "key fob": "keyfob"
  "flip flops": "flipflops"
  "keep watch": "keepeye"
  "keep watch over": "keepeye"
  "watch over": "keepeye"
  "look after": "keepeye"
  "keep tabs on": "keepeye"
  "in my eyes": "glare"
  "too much light": "glare"
  "look out for": "keepeye"
  "watch out for": "keepeye"
  "carbon dioxide": "co2"
  "c02": "co2"
  "pm2.5": "pm25"
  "pm 2.5": "pm25"
  "pm2 5": "pm25"
  "fresh air": "freshair"
  "clean air": "cleanair"
  "as soon as": "assoonas"
  "in case": "incase"
  "as well as": "aswellas"
  "boil over": "boilover"
  "boils over": "boilover"
  "boiling over": "boilover"
  "gas leak": "leakgas"
  "leaking gas": "leakgas"
  "water on the floor": "puddle"
  "i am boiling": "i am sweltering"
  "im boiling": "i am sweltering"
  "hot plate": "hotplate"
  "front door": "door"
  "back door": "door"
  "garage door": "door"
  "fridge door": "fridge"
  "oven door": "door"
  "microwave door": "door"
  "dishwasher door": "door"
  "hair straightener": "straightener"
  "curling iron": "iron"
  "wet floor": "puddle"
  "coffee machine": "coffeemachine"
  "coffee maker": "coffeemachine"
  "espresso machine": "coffeemachine"
  "hair dryer": "hairdryer"
  "3d printer": "3dprinter"
  "ethanol bottle": "ethanolbottle"
  "turned on": "on"
  "switched on": "on"
  "left on": "left on"
  "right now": "now"
  "half an hour": "30 minute"
  "an hour": "1 hour"
  "a minute": "1 minute"
  "a day": "1 day"
  "the sun": "sun"
  "the dark": "darkness"
  "soldering station": "soldering iron"
  "air quality": "airquality"
  "quality of the air": "airquality"
  "living room": "livingroom"
  "sitting room": "livingroom"
  "dining room": "diningroom"
  "meeting room": "meetingroom"
  "conference room": "meetingroom"
  "server room": "serverroom"
  "utility room": "utilityroom"
  "laundry room": "laundryroom"
  "kids room": "nursery"
  "kids' room": "nursery"
  "in use": "occupied"
  "light level": "light"
  "light levels": "light"
contractions:
  "where's": "where is"
  "what's": "what is"
  "it's": "it is"
  "that's": "that is"
  "isn't": "is not"
  "aren't": "are not"
  "don't": "do not"
  "doesn't": "does not"
  "didn't": "did not"
  "can't": "can not"
  "cannot": "can not"
  "won't": "will not"
  "i'm": "i am"
  "i've": "i have"
  "there's": "there is"
  "wasn't": "was not"
  "haven't": "have not"
  "hasn't": "has not"
  "shouldn't": "should not"
  "gimme": "give me"
  "gimmie": "give me"
  "lemme": "let me"
  "where'd": "where did"
  "i'd": "i would"
  "what'd": "what did"
  "how'd": "how did"
  # common misspellings that typo repair leaves alone (under 4 letters apart, or words of English themselves)
  "knwo": "know"
  "somthing": "something"
  "summat": "something"  # dialect
  # function words as people type them in a hurry (too short, or English words, for typo repair)
  "waht": "what"
  "wat": "what"
  "wht": "what"
  "whta": "what"
  "wher": "where"
  "whre": "where"
  "wehre": "where"
  "teh": "the"
  "hte": "the"
  "pls": "please"
  "plz": "please"
  "ur": "your"
  "u": "you"
irregular:
  "heating": "heater"
  "boiler": "boiler"  # the appliance, not "boil"  # "the heating is on": the heater, not warmth
  "orchid": "plant"
  "orchids": "plant"
  "cactus": "plant"
  "cacti": "plant"
  "succulent": "plant"
  "succulents": "plant"
  "fern": "plant"
  "ferns": "plant"
  "bonsai": "plant"
  "monstera": "plant"
  "houseplant": "plant"
  "houseplants": "plant"
  "ficus": "plant"
  "palm": "plant"
  "brought": "bring"
  "spilt": "spill"
  "burnt": "burn"
  "gave": "give"
  "given": "give"
  "took": "take"
  "taken": "take"
  "sent": "send"
  "got": "get"
  "put": "put"
  "lit": "lit"
  "best": "best"
  "better": "better"
  "worst": "bad"
  "hotter": "hot"
  "hottest": "hot"
  "wetter": "wet"
  "wettest": "wet"
  "dimmer": "dim"
  "dimmest": "dim"
  "glasses": "glasses"
  "keys": "key"
  "less": "less"
  "nuts": "nuts"
  "children": "children"
  "people": "people"
  "sunglasses": "sunglasses"
  "headphones": "headphones"
  "earphones": "earphones"
  "shoes": "shoes"
  "chips": "chips"
  "crisps": "crisps"
  "sweets": "sweets"
  "snacks": "snacks"
  "pills": "pills"
  "meds": "meds"
  "lights": "lights"
  "tablets": "tablets"
  "vitamins": "vitamins"
  "drugs": "drugs"
  "was": "was"
  "has": "has"
  "is": "is"
  "this": "this"
  "dress": "dress"
  "glass": "glass"
  "specs": "specs"
  "airpods": "airpods"
  "earbuds": "earbuds"
  "toys": "toys"
  "boots": "boots"
  "slippers": "slippers"
  "sneakers": "sneakers"
  "treats": "treats"
  "cookies": "cookies"
  "biscuits": "biscuits"
  "painkillers": "painkillers"
  "its": "its"
  "us": "us"
  "news": "news"
not_tasks:  # what the drone cannot do: the words that ask for it
  "set timers, alarms or reminders": ["timer", "reminder", "remind", "alarm"]
  "play music": ["music", "song", "songs", "playlist", "podcast"]
  "make tea or coffee (the drone only drops what its station loads)": ["tea", "cuppa"]
  "send messages or e-mails": ["email", "emails"]
  "tell the time": ["whattime"]
  "read the news": ["news", "headlines"]
  "sense outdoors (the drone flies inside this space)": ["weather", "forecast", "raining", "rain", "snowing", "snow", "outside", "outdoors"]
switch_verbs:  # what the drone cannot do: the words that ask for it
  "turn things on or off": ["turn", "switch", "dim"]
  "open, close or lock things": ["shut", "close", "open", "lock", "unlock"]
  "unplug things": ["unplug"]
objects:  # canonical name: [synonyms]
  "phone": ["mobile", "cellphone", "cell", "smartphone", "iphone", "android", "handy", "telephone", "mobilephone", "fone"]
  "keys": ["key", "keychain", "keyring", "carkey", "keyfob", "fob"]
  "wallet": ["purse", "billfold", "cardholder"]
  "glasses": ["spectacles", "specs", "eyeglasses", "sunglasses", "eyewear", "reading glasses", "shades", "bifocals", "varifocals", "sunnies"]
  "remote": ["remotecontrol", "clicker", "controller", "tvremote", "zapper", "doofer"]
  "laptop": ["notebookcomputer", "macbook", "computer", "pc", "chromebook", "thinkpad"]
  "headphones": ["earphones", "earbuds", "airpods", "headset", "earpods", "buds"]
  "watch": ["smartwatch", "wristwatch", "fitbit"]
  "bag": ["backpack", "handbag", "rucksack", "satchel", "tote", "briefcase", "holdall", "schoolbag", "bumbag", "duffel"]
  "cup": ["mug", "tumbler", "beaker"]
  "bottle": ["flask", "waterbottle", "thermos"]
  "book": ["novel", "paperback", "hardback"]
  "charger": ["cable", "powerbank", "adapter", "adaptor"]
  "umbrella": ["brolly", "parasol"]
  "pen": ["pencil", "biro", "marker", "crayon"]
  "tablet": ["ipad"]
  "camera": []
  "ball": []
  "toy": ["toys", "teddy", "doll", "lego"]
  "shoes": ["shoe", "sneakers", "slippers", "boots", "trainers", "trainer", "sandals", "sandal", "flipflops", "heels", "loafers", "wellies", "wellingtons", "crocs", "plimsolls"]
  "jacket": ["coat", "hoodie", "sweater", "jumper", "pullover", "fleece", "cardigan", "cardi", "blazer", "anorak", "parka", "raincoat", "gilet", "windbreaker"]
  "hat": ["cap", "beanie"]
  "medicine": ["meds", "medication", "pills", "pill", "painkiller", "aspirin", "ibuprofen", "paracetamol", "vitamins", "prescription", "inhaler", "drugs", "tablets", "capsules", "capsule", "antihistamines", "antihistamine", "lozenges", "antibiotics", "antibiotic", "insulin", "antacid", "antacids", "nurofen", "calpol", "tylenol", "advil", "panadol", "remedies"]
  "cat": ["kitten", "kitty"]
  "fish": ["goldfish"]
  "bird": ["parrot", "budgie", "canary"]
  "hamster": ["gerbil", "guineapig"]
  "rabbit": ["bunny"]
  "dog": ["puppy"]
  "ethanol bottle": ["ethanol", "ethanolbottle"]
payloads:  # canonical name: [synonyms]
  "medicine": ["meds", "medication", "pills", "pill", "tablets", "painkiller", "painkillers", "aspirin", "ibuprofen", "paracetamol", "vitamins", "prescription", "inhaler", "drugs", "remedy", "dose", "capsules", "capsule", "antihistamines", "antihistamine", "lozenges", "antibiotics", "antibiotic", "insulin", "antacid", "antacids", "nurofen", "calpol", "tylenol", "advil", "panadol", "remedies", "plasters", "plaster", "bandage", "syrup", "drops"]
  "snack": ["snacks", "candy", "chocolate", "cookie", "cookies", "biscuit", "biscuits", "chips", "crisps", "granola", "nuts", "fruit", "apple", "banana", "sweets", "treat", "treats", "cracker", "bar", "sandwich", "cake", "muffin", "yoghurt", "yogurt", "biccy", "biccies", "bickies", "choccy", "sweetie", "sweeties", "lolly", "pretzel", "pretzels", "popcorn", "doughnut", "donut", "brownie", "pastry", "croissant", "bagel", "grapes", "crackers", "peanuts", "almonds", "flapjack", "scone", "bun", "nibbles", "munchies", "grub", "sarnie", "butty", "toastie", "cereal"]
  "poison": ["ratpoison", "bait", "pesticide", "insecticide", "rodenticide", "trap", "repellent", "weedkiller", "mousetrap"]
  "water": ["drink", "juice", "lemonade", "squash", "cola", "beverage", "refreshment", "smoothie", "h2o"]
  "seeds": ["seed", "birdseed", "birdfeed"]
rooms:  # canonical name: [synonyms]
  "kitchen": ["kitchenette"]
  "living room": ["livingroom", "lounge", "living"]
  "bedroom": []
  "hall": ["hallway", "corridor", "entrance"]
  "bathroom": ["toilet", "restroom"]
  "dining room": ["diningroom"]
  "meeting room": ["meetingroom"]
  "office": []
  "lab": ["laboratory", "workshop"]
  "nursery": []
  "basement": ["cellar"]
  "laundry room": ["laundryroom", "laundry"]
  "server room": ["serverroom"]
  "study": []
  "den": []
  "utility room": ["utility", "utilityroom"]
  "playroom": []
  "attic": ["loft"]
  "conservatory": ["sunroom"]
  "landing": []
  "pantry": ["larder"]
number_words:
  "one": 1.0
  "two": 2.0
  "three": 3.0
  "four": 4.0
  "five": 5.0
  "six": 6.0
  "seven": 7.0
  "eight": 8.0
  "nine": 9.0
  "ten": 10.0
  "fifteen": 15.0
  "twenty": 20.0
  "thirty": 30.0
  "forty": 40.0
  "fortyfive": 45.0
  "fifty": 50.0
  "sixty": 60.0
  "ninety": 90.0
time_units_s:
  "second": 1.0
  "sec": 1.0
  "s": 1.0
  "minute": 60.0
  "min": 60.0
  "mins": 60.0
  "hour": 3600.0
  "hr": 3600.0
  "hrs": 3600.0
  "h": 3600.0
  "day": 86400.0
time_of_day_s:
  "tonight": 28800.0
  "overnight": 28800.0
  "today": 28800.0
  "afternoon": 14400.0
  "morning": 14400.0
  "evening": 14400.0
occupancy:  # somebody there (occupied) or nobody (free)
  occupied: ["taken", "occupied", "busy"]
  free: ["free", "empty", "available", "vacant", "unoccupied"]
criteria:  # "modality decision": the words that name it (before negation)
  temperature maximum: ["warm", "hot", "sweltering", "sweating", "roasting", "toasty", "heated", "cozy", "cosy", "snug", "snuggly", "balmy", "temperature", "heat", "warmth", "tepid", "sweaty", "baking", "scorching", "sizzling", "overheated"]
  temperature minimum: ["cool", "cold", "chilly", "chill", "freezing", "frigid", "breezy", "drafty", "draughty", "nippy", "icy", "coolness", "shivering", "shiver", "shivery", "frozen", "baltic", "perishing"]
  humidity maximum: ["humid", "damp", "moist", "wet", "muggy", "steamy", "soggy", "dank", "humidity", "moisture", "dampness", "wetness", "steam"]
  humidity minimum: ["dry", "arid", "dryness", "parched"]
  light maximum: ["bright", "sunny", "sunlit", "lit", "illuminated", "light", "brightness", "sunlight", "sun", "sunshine", "daylight", "luminous", "lighting"]
  light minimum: ["dark", "dim", "shady", "shaded", "gloomy", "shadowy", "unlit", "shade", "shadow", "darkness"]
  pm25 maximum: ["smoky", "dusty", "polluted", "hazy", "particulate", "particle", "pm25", "dust", "smog", "sooty"]
  pm25 minimum: ["clean", "cleanair", "spotless", "unpolluted"]
  co2 maximum: ["stuffy", "stale", "co2", "airless", "crowded"]
  co2 minimum: ["fresh", "freshair", "airy", "ventilated", "breathable"]
  alcohol maximum: ["boozy", "alcohol", "ethanol", "fumy"]
criterion_words:  # the plain word for each criterion; the first eight in CLARIFY_OPTIONS order are the options
  temperature maximum: "warmest"
  temperature minimum: "coolest"
  humidity maximum: "most humid"
  humidity minimum: "driest"
  light maximum: "brightest"
  light minimum: "darkest"
  pm25 minimum: "cleanest air"
  co2 minimum: "freshest air"
  pm25 maximum: "smokiest"
  co2 maximum: "stuffiest"
  alcohol maximum: "most alcohol vapour"
  alcohol minimum: "least alcohol vapour"
measure_nouns:  # a word that names a quantity to read: the modalities it reads
  "temperature": [temperature]
  "temp": [temperature]
  "degrees": [temperature]
  "humidity": [humidity]
  "moisture": [humidity]
  "light": [light]
  "brightness": [light]
  "lighting": [light]
  "lux": [light]
  "co2": [co2]
  "pm25": [pm25]
  "particulate": [pm25]
  "dust": [pm25]
  "alcohol": [alcohol]
  "ethanol": [alcohol]
  "airquality": [pm25, co2]
  "air": [pm25, co2]
